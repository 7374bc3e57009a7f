// The run journal: one SQLite database per data directory (WAL, one transaction per sample).
// Everything a run did is here: the exact text of every configuration file and their hash, every sample with
// setpoints, readbacks, raw outputs, image statistics, validity and reason, the model's
// hyperparameters at each refit, state transitions and beam images. A committed sample survives
// SIGKILL; a resumed run replays its samples from here.
#pragma once

#include <cstdint>
#include <filesystem>
#include <mutex>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "core/error.h"

struct sqlite3;

namespace alignd::daemon {

class JournalError : public Error {
public:
    using Error::Error;
};

using Named = std::vector<std::pair<std::string, double>>;

// One file a run's configuration was built from.
struct ConfigFile {
    std::string path;
    std::string text;  // byte for byte
};

// SHA-256 over every file in order, each framed as its byte length in decimal, a newline and its
// text: changing, adding or removing any file (an include: included) changes it; moving the
// folder does not.
std::string config_hash(const std::vector<ConfigFile>& files);

struct RunInfo {
    std::int64_t id = 0;
    std::string problem;      // the configuration's name (the Config PV's choice)
    std::string config_path;  // where the text was read from
    std::string config_text;  // the top-level file, byte for byte
    // Every file the configuration was built from: the top-level one, then each include: as read.
    // begin_run() with none given journals {config_path, config_text}.
    std::vector<ConfigFile> config_files;
    std::string config_hash;  // config_hash(config_files); computed by begin_run() when empty
    std::vector<std::string> dofs;
    std::vector<std::string> units;
    std::vector<double> snapshot;         // every DOF's readback when Start was written
    std::vector<double> lower, upper;     // search bounds per DOF (EGU)
    std::vector<std::string> objectives;  // objective names, for reports
    double started = 0;                   // Unix seconds
    double ended = 0;                     // 0 while running
    std::string status;                   // running, converged, stopped, failed, interrupted
    std::string message;
};

struct Sample {
    std::int64_t run_id = 0;
    int seq = 0;                    // 0-based evaluation index within the run
    int batch = 0;                  // which ask() produced it
    std::string phase;              // init, optimize, best
    std::vector<double> setpoints;  // per DOF, run order (EGU)
    std::vector<double> readbacks;  // per DOF, after verified arrival (EGU)
    Named outputs;                  // raw objective inputs (flux, sigma_x, ...)
    Named image;                    // image statistics (cx, cy, peak, saturated, ...)
    bool valid = false;
    std::string reason;             // empty when valid
    std::optional<double> fitness;  // the composite fitness, when valid
    double t_requested = 0;         // Unix seconds: move commanded
    double t_arrived = 0;           // every motor reported arrival
    double t_measured = 0;          // detectors read
};

struct Refit {
    std::int64_t run_id = 0;
    int samples = 0;    // observations the model was fitted on
    std::string model;  // output name, or "validity"
    Named hyperparameters;
    double t = 0;
};

struct Event {
    double t = 0;
    std::string state;
    std::string message;
};

struct BeamImage {
    std::string label;  // start, best
    int width = 0, height = 0;
    std::vector<unsigned char> png;
};

class Journal {
public:
    // Opens or creates `path` (its folder must exist). Throws JournalError naming the file.
    explicit Journal(const std::filesystem::path& path);
    ~Journal();
    Journal(const Journal&) = delete;
    Journal& operator=(const Journal&) = delete;

    const std::filesystem::path& path() const { return path_; }

    // Creates a run with status "running"; fills and returns its id.
    std::int64_t begin_run(RunInfo run);
    // One transaction: when this returns, the sample is on disk.
    void record_sample(const Sample& s);
    void record_refit(const Refit& r);
    // Every model refit at one tell, in one transaction.
    void record_refits(const std::vector<Refit>& refits);
    void record_event(std::int64_t run_id, const Event& e);
    void record_image(std::int64_t run_id, const BeamImage& img);
    void end_run(std::int64_t run_id, const std::string& status, const std::string& message);

    std::vector<RunInfo> runs() const;
    RunInfo run(std::int64_t id) const;  // throws JournalError if absent
    // The latest run still marked "running": the process that ran it died.
    std::optional<RunInfo> interrupted_run() const;
    std::vector<Sample> samples(std::int64_t run_id) const;
    std::vector<Refit> refits(std::int64_t run_id) const;
    std::vector<Event> events(std::int64_t run_id) const;
    std::vector<BeamImage> images(std::int64_t run_id) const;
    // PRAGMA integrity_check == "ok".
    bool intact() const;

private:
    void exec(const char* sql) const;
    std::filesystem::path path_;
    sqlite3* db_ = nullptr;
    // One connection shared by the run thread and the service loop: every public method holds
    // this for its whole transaction, so transactions never interleave.
    mutable std::recursive_mutex m_;
};

// Unix time now, in seconds.
double unix_now();

}  // namespace alignd::daemon
