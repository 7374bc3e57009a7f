#include "daemon/journal/journal.h"

#include <sqlite3.h>

#include <chrono>
#include <limits>

#include "daemon/journal/sha256.h"

namespace alignd::daemon {
namespace {

constexpr const char* schema = R"sql(
CREATE TABLE IF NOT EXISTS runs (
  id INTEGER PRIMARY KEY AUTOINCREMENT,
  problem TEXT NOT NULL, config_path TEXT NOT NULL, config_text TEXT NOT NULL, config_hash TEXT NOT NULL,
  started REAL NOT NULL, ended REAL NOT NULL DEFAULT 0,
  status TEXT NOT NULL, message TEXT NOT NULL DEFAULT '');
CREATE TABLE IF NOT EXISTS run_dofs (
  run_id INTEGER NOT NULL REFERENCES runs(id), idx INTEGER NOT NULL,
  name TEXT NOT NULL, units TEXT NOT NULL, snapshot REAL NOT NULL, lower REAL NOT NULL, upper REAL NOT NULL,
  PRIMARY KEY (run_id, idx));
CREATE TABLE IF NOT EXISTS run_config_files (
  run_id INTEGER NOT NULL REFERENCES runs(id), idx INTEGER NOT NULL,
  path TEXT NOT NULL, text TEXT NOT NULL, PRIMARY KEY (run_id, idx));
CREATE TABLE IF NOT EXISTS run_objectives (
  run_id INTEGER NOT NULL REFERENCES runs(id), idx INTEGER NOT NULL, name TEXT NOT NULL, PRIMARY KEY (run_id, idx));
CREATE TABLE IF NOT EXISTS samples (
  id INTEGER PRIMARY KEY AUTOINCREMENT,
  run_id INTEGER NOT NULL REFERENCES runs(id), seq INTEGER NOT NULL, batch INTEGER NOT NULL,
  phase TEXT NOT NULL, valid INTEGER NOT NULL, reason TEXT NOT NULL, fitness REAL,
  t_requested REAL NOT NULL, t_arrived REAL NOT NULL, t_measured REAL NOT NULL,
  UNIQUE (run_id, seq));
-- kind: setpoint and readback (idx = DOF index), output and image (by name).
CREATE TABLE IF NOT EXISTS sample_values (
  sample_id INTEGER NOT NULL REFERENCES samples(id), kind TEXT NOT NULL, idx INTEGER NOT NULL,
  name TEXT NOT NULL, value REAL);
CREATE INDEX IF NOT EXISTS sample_values_by_sample ON sample_values(sample_id);
CREATE TABLE IF NOT EXISTS refits (
  id INTEGER PRIMARY KEY AUTOINCREMENT,
  run_id INTEGER NOT NULL REFERENCES runs(id), samples INTEGER NOT NULL, model TEXT NOT NULL, t REAL NOT NULL);
CREATE TABLE IF NOT EXISTS refit_values (
  refit_id INTEGER NOT NULL REFERENCES refits(id), idx INTEGER NOT NULL, name TEXT NOT NULL, value REAL);
CREATE TABLE IF NOT EXISTS events (
  run_id INTEGER NOT NULL REFERENCES runs(id), t REAL NOT NULL, state TEXT NOT NULL, message TEXT NOT NULL);
CREATE TABLE IF NOT EXISTS images (
  run_id INTEGER NOT NULL REFERENCES runs(id), label TEXT NOT NULL,
  width INTEGER NOT NULL, height INTEGER NOT NULL, png BLOB NOT NULL, PRIMARY KEY (run_id, label));
)sql";

// A prepared statement owned by one object; binds by position, steps, reads columns.
class Statement {
public:
    Statement(sqlite3* db, const char* sql, const std::filesystem::path& where) : db_(db), where_(where) {
        if (sqlite3_prepare_v2(db, sql, -1, &st_, nullptr) != SQLITE_OK) fail("prepare");
    }
    ~Statement() { sqlite3_finalize(st_); }
    Statement(const Statement&) = delete;
    Statement& operator=(const Statement&) = delete;

    Statement& bind(int i, std::int64_t v) { return check(sqlite3_bind_int64(st_, i, v)); }
    Statement& bind(int i, int v) { return check(sqlite3_bind_int64(st_, i, v)); }
    Statement& bind(int i, double v) { return check(sqlite3_bind_double(st_, i, v)); }
    Statement& bind(int i, const std::string& v) {
        return check(sqlite3_bind_text(st_, i, v.data(), static_cast<int>(v.size()), SQLITE_TRANSIENT));
    }
    Statement& bind(int i, std::optional<double> v) {
        return v ? bind(i, *v) : check(sqlite3_bind_null(st_, i));
    }
    Statement& bind_blob(int i, const std::vector<unsigned char>& v) {
        return check(sqlite3_bind_blob(st_, i, v.data(), static_cast<int>(v.size()), SQLITE_TRANSIENT));
    }
    // True while a row is available.
    bool step() {
        const int rc = sqlite3_step(st_);
        if (rc == SQLITE_ROW) return true;
        if (rc == SQLITE_DONE) return false;
        fail("step");
        return false;
    }
    void run() {
        step();
        sqlite3_reset(st_);
        sqlite3_clear_bindings(st_);
    }
    std::int64_t integer(int c) const { return sqlite3_column_int64(st_, c); }
    double real(int c) const { return sqlite3_column_double(st_, c); }
    bool null(int c) const { return sqlite3_column_type(st_, c) == SQLITE_NULL; }
    std::string text(int c) const {
        const auto* p = reinterpret_cast<const char*>(sqlite3_column_text(st_, c));
        return p ? std::string(p, static_cast<std::size_t>(sqlite3_column_bytes(st_, c))) : std::string();
    }
    std::vector<unsigned char> blob(int c) const {
        const auto* p = static_cast<const unsigned char*>(sqlite3_column_blob(st_, c));
        return p ? std::vector<unsigned char>(p, p + sqlite3_column_bytes(st_, c))
                 : std::vector<unsigned char>();
    }

private:
    Statement& check(int rc) {
        if (rc != SQLITE_OK) fail("bind");
        return *this;
    }
    [[noreturn]] void fail(const char* what) const {
        throw JournalError("journal " + where_.string() + ": " + what + ": " + sqlite3_errmsg(db_));
    }
    sqlite3* db_;
    sqlite3_stmt* st_ = nullptr;
    const std::filesystem::path& where_;
};

// BEGIN IMMEDIATE ... COMMIT, rolled back if the scope is left by an exception.
class Transaction {
public:
    Transaction(sqlite3* db, const std::filesystem::path& where) : db_(db), where_(where) {
        exec("BEGIN IMMEDIATE");
    }
    ~Transaction() {
        if (!done_) sqlite3_exec(db_, "ROLLBACK", nullptr, nullptr, nullptr);
    }
    void commit() {
        exec("COMMIT");
        done_ = true;
    }

private:
    void exec(const char* sql) {
        if (sqlite3_exec(db_, sql, nullptr, nullptr, nullptr) != SQLITE_OK)
            throw JournalError("journal " + where_.string() + ": " + sql + ": " + sqlite3_errmsg(db_));
    }
    sqlite3* db_;
    const std::filesystem::path& where_;
    bool done_ = false;
};

}  // namespace

double unix_now() {
    return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
}

Journal::Journal(const std::filesystem::path& path) : path_(path) {
    const int rc = sqlite3_open_v2(
        path.c_str(), &db_, SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE | SQLITE_OPEN_FULLMUTEX, nullptr);
    if (rc != SQLITE_OK) {
        const std::string msg = db_ ? sqlite3_errmsg(db_) : "out of memory";
        sqlite3_close(db_);
        throw JournalError("journal " + path.string() + ": cannot open: " + msg);
    }
    sqlite3_busy_timeout(db_, 5000);
    // WAL: a reader (alignd export while the daemon runs) never blocks the writer. synchronous=FULL
    // syncs the WAL at every commit, so a committed sample survives power loss, not only SIGKILL.
    exec("PRAGMA journal_mode=WAL");
    exec("PRAGMA synchronous=FULL");
    exec("PRAGMA foreign_keys=ON");
    exec(schema);
}

Journal::~Journal() {
    sqlite3_close(db_);
}

void Journal::exec(const char* sql) const {
    char* err = nullptr;
    if (sqlite3_exec(db_, sql, nullptr, nullptr, &err) != SQLITE_OK) {
        const std::string msg = err ? err : sqlite3_errmsg(db_);
        sqlite3_free(err);
        throw JournalError("journal " + path_.string() + ": " + msg);
    }
}

std::string config_hash(const std::vector<ConfigFile>& files) {
    std::string framed;
    for (const auto& f : files) framed += std::to_string(f.text.size()) + "\n" + f.text;
    return sha256_hex(framed);
}

std::int64_t Journal::begin_run(RunInfo run) {
    std::lock_guard<std::recursive_mutex> lock(m_);
    if (run.units.size() < run.dofs.size()) run.units.resize(run.dofs.size());
    if (run.snapshot.size() < run.dofs.size()) run.snapshot.resize(run.dofs.size(), 0.0);
    if (run.lower.size() < run.dofs.size()) run.lower.resize(run.dofs.size(), 0.0);
    if (run.upper.size() < run.dofs.size()) run.upper.resize(run.dofs.size(), 1.0);
    if (run.config_files.empty()) run.config_files.push_back({run.config_path, run.config_text});
    if (run.config_hash.empty()) run.config_hash = config_hash(run.config_files);
    if (run.started == 0) run.started = unix_now();
    Transaction tx(db_, path_);
    Statement ins(
        db_,
        "INSERT INTO runs(problem, config_path, config_text, config_hash, started, status, message) "
        "VALUES (?,?,?,?,?,'running',?)",
        path_);
    ins.bind(1, run.problem).bind(2, run.config_path).bind(3, run.config_text).bind(4, run.config_hash);
    ins.bind(5, run.started).bind(6, run.message).run();
    const std::int64_t id = sqlite3_last_insert_rowid(db_);
    Statement dof(
        db_, "INSERT INTO run_dofs(run_id, idx, name, units, snapshot, lower, upper) VALUES (?,?,?,?,?,?,?)",
        path_);
    for (std::size_t i = 0; i < run.dofs.size(); ++i)
        dof.bind(1, id)
            .bind(2, static_cast<int>(i))
            .bind(3, run.dofs[i])
            .bind(4, run.units[i])
            .bind(5, run.snapshot[i])
            .bind(6, run.lower[i])
            .bind(7, run.upper[i])
            .run();
    Statement file(db_, "INSERT INTO run_config_files(run_id, idx, path, text) VALUES (?,?,?,?)", path_);
    for (std::size_t i = 0; i < run.config_files.size(); ++i)
        file.bind(1, id)
            .bind(2, static_cast<int>(i))
            .bind(3, run.config_files[i].path)
            .bind(4, run.config_files[i].text)
            .run();
    Statement obj(db_, "INSERT INTO run_objectives(run_id, idx, name) VALUES (?,?,?)", path_);
    for (std::size_t i = 0; i < run.objectives.size(); ++i)
        obj.bind(1, id).bind(2, static_cast<int>(i)).bind(3, run.objectives[i]).run();
    tx.commit();
    return id;
}

void Journal::record_sample(const Sample& s) {
    std::lock_guard<std::recursive_mutex> lock(m_);
    Transaction tx(db_, path_);
    Statement ins(
        db_,
        "INSERT INTO samples(run_id, seq, batch, phase, valid, reason, fitness, t_requested, t_arrived, "
        "t_measured) VALUES (?,?,?,?,?,?,?,?,?,?)",
        path_);
    ins.bind(1, s.run_id).bind(2, s.seq).bind(3, s.batch).bind(4, s.phase).bind(5, s.valid ? 1 : 0);
    ins.bind(6, s.reason)
        .bind(7, s.fitness)
        .bind(8, s.t_requested)
        .bind(9, s.t_arrived)
        .bind(10, s.t_measured);
    ins.run();
    const std::int64_t id = sqlite3_last_insert_rowid(db_);
    Statement val(db_, "INSERT INTO sample_values(sample_id, kind, idx, name, value) VALUES (?,?,?,?,?)",
                  path_);
    const std::string setpoint = "setpoint", readback = "readback", output = "output", image = "image", none;
    for (std::size_t i = 0; i < s.setpoints.size(); ++i)
        val.bind(1, id)
            .bind(2, setpoint)
            .bind(3, static_cast<int>(i))
            .bind(4, none)
            .bind(5, s.setpoints[i])
            .run();
    for (std::size_t i = 0; i < s.readbacks.size(); ++i)
        val.bind(1, id)
            .bind(2, readback)
            .bind(3, static_cast<int>(i))
            .bind(4, none)
            .bind(5, s.readbacks[i])
            .run();
    for (std::size_t i = 0; i < s.outputs.size(); ++i)
        val.bind(1, id)
            .bind(2, output)
            .bind(3, static_cast<int>(i))
            .bind(4, s.outputs[i].first)
            .bind(5, s.outputs[i].second)
            .run();
    for (std::size_t i = 0; i < s.image.size(); ++i)
        val.bind(1, id)
            .bind(2, image)
            .bind(3, static_cast<int>(i))
            .bind(4, s.image[i].first)
            .bind(5, s.image[i].second)
            .run();
    tx.commit();
}

void Journal::record_refit(const Refit& r) {
    record_refits({r});
}

void Journal::record_refits(const std::vector<Refit>& refits) {
    if (refits.empty()) return;
    std::lock_guard<std::recursive_mutex> lock(m_);
    Transaction tx(db_, path_);
    Statement ins(db_, "INSERT INTO refits(run_id, samples, model, t) VALUES (?,?,?,?)", path_);
    Statement val(db_, "INSERT INTO refit_values(refit_id, idx, name, value) VALUES (?,?,?,?)", path_);
    for (const Refit& r : refits) {
        ins.bind(1, r.run_id).bind(2, r.samples).bind(3, r.model).bind(4, r.t == 0 ? unix_now() : r.t).run();
        const std::int64_t id = sqlite3_last_insert_rowid(db_);
        for (std::size_t i = 0; i < r.hyperparameters.size(); ++i)
            val.bind(1, id)
                .bind(2, static_cast<int>(i))
                .bind(3, r.hyperparameters[i].first)
                .bind(4, r.hyperparameters[i].second)
                .run();
    }
    tx.commit();
}

void Journal::record_event(std::int64_t run_id, const Event& e) {
    std::lock_guard<std::recursive_mutex> lock(m_);
    Statement ins(db_, "INSERT INTO events(run_id, t, state, message) VALUES (?,?,?,?)", path_);
    ins.bind(1, run_id).bind(2, e.t == 0 ? unix_now() : e.t).bind(3, e.state).bind(4, e.message).run();
}

void Journal::record_image(std::int64_t run_id, const BeamImage& img) {
    std::lock_guard<std::recursive_mutex> lock(m_);
    Statement ins(db_, "INSERT OR REPLACE INTO images(run_id, label, width, height, png) VALUES (?,?,?,?,?)",
                  path_);
    ins.bind(1, run_id).bind(2, img.label).bind(3, img.width).bind(4, img.height).bind_blob(5, img.png).run();
}

void Journal::end_run(std::int64_t run_id, const std::string& status, const std::string& message) {
    std::lock_guard<std::recursive_mutex> lock(m_);
    Statement up(db_, "UPDATE runs SET status = ?, message = ?, ended = ? WHERE id = ?", path_);
    up.bind(1, status).bind(2, message).bind(3, unix_now()).bind(4, run_id).run();
}

std::vector<RunInfo> Journal::runs() const {
    std::lock_guard<std::recursive_mutex> lock(m_);
    std::vector<RunInfo> out;
    Statement q(db_,
                "SELECT id, problem, config_path, config_text, config_hash, started, ended, status, message "
                "FROM runs "
                "ORDER BY id",
                path_);
    while (q.step()) {
        RunInfo r;
        r.id = q.integer(0);
        r.problem = q.text(1);
        r.config_path = q.text(2);
        r.config_text = q.text(3);
        r.config_hash = q.text(4);
        r.started = q.real(5);
        r.ended = q.real(6);
        r.status = q.text(7);
        r.message = q.text(8);
        out.push_back(std::move(r));
    }
    Statement d(db_, "SELECT name, units, snapshot, lower, upper FROM run_dofs WHERE run_id = ? ORDER BY idx",
                path_);
    Statement o(db_, "SELECT name FROM run_objectives WHERE run_id = ? ORDER BY idx", path_);
    Statement f(db_, "SELECT path, text FROM run_config_files WHERE run_id = ? ORDER BY idx", path_);
    for (auto& r : out) {
        f.bind(1, r.id);
        while (f.step()) r.config_files.push_back({f.text(0), f.text(1)});
        f.run();
        d.bind(1, r.id);
        while (d.step()) {
            r.dofs.push_back(d.text(0));
            r.units.push_back(d.text(1));
            r.snapshot.push_back(d.real(2));
            r.lower.push_back(d.real(3));
            r.upper.push_back(d.real(4));
        }
        d.run();
        o.bind(1, r.id);
        while (o.step()) r.objectives.push_back(o.text(0));
        o.run();
    }
    return out;
}

RunInfo Journal::run(std::int64_t id) const {
    for (auto& r : runs())
        if (r.id == id) return r;
    throw JournalError("journal " + path_.string() + ": no run " + std::to_string(id));
}

std::optional<RunInfo> Journal::interrupted_run() const {
    std::optional<RunInfo> last;
    for (auto& r : runs())
        if (r.status == "running") last = r;
    return last;
}

std::vector<Sample> Journal::samples(std::int64_t run_id) const {
    std::lock_guard<std::recursive_mutex> lock(m_);
    std::vector<Sample> out;
    std::vector<std::int64_t> ids;
    Statement q(db_,
                "SELECT id, seq, batch, phase, valid, reason, fitness, t_requested, t_arrived, t_measured "
                "FROM samples "
                "WHERE run_id = ? ORDER BY seq",
                path_);
    q.bind(1, run_id);
    while (q.step()) {
        Sample s;
        s.run_id = run_id;
        ids.push_back(q.integer(0));
        s.seq = static_cast<int>(q.integer(1));
        s.batch = static_cast<int>(q.integer(2));
        s.phase = q.text(3);
        s.valid = q.integer(4) != 0;
        s.reason = q.text(5);
        if (!q.null(6)) s.fitness = q.real(6);
        s.t_requested = q.real(7);
        s.t_arrived = q.real(8);
        s.t_measured = q.real(9);
        out.push_back(std::move(s));
    }
    Statement v(db_,
                "SELECT kind, idx, name, value FROM sample_values WHERE sample_id = ? ORDER BY kind, idx",
                path_);
    for (std::size_t i = 0; i < out.size(); ++i) {
        v.bind(1, ids[i]);
        while (v.step()) {
            const std::string kind = v.text(0);
            const auto idx = static_cast<std::size_t>(v.integer(1));
            const double value = v.null(3) ? std::numeric_limits<double>::quiet_NaN() : v.real(3);
            auto put = [&](std::vector<double>& vec) {
                if (vec.size() <= idx) vec.resize(idx + 1, std::numeric_limits<double>::quiet_NaN());
                vec[idx] = value;
            };
            if (kind == "setpoint")
                put(out[i].setpoints);
            else if (kind == "readback")
                put(out[i].readbacks);
            else if (kind == "output")
                out[i].outputs.emplace_back(v.text(2), value);
            else if (kind == "image")
                out[i].image.emplace_back(v.text(2), value);
        }
        v.run();
    }
    return out;
}

std::vector<Refit> Journal::refits(std::int64_t run_id) const {
    std::lock_guard<std::recursive_mutex> lock(m_);
    std::vector<Refit> out;
    std::vector<std::int64_t> ids;
    Statement q(db_, "SELECT id, samples, model, t FROM refits WHERE run_id = ? ORDER BY id", path_);
    q.bind(1, run_id);
    while (q.step()) {
        Refit r;
        r.run_id = run_id;
        ids.push_back(q.integer(0));
        r.samples = static_cast<int>(q.integer(1));
        r.model = q.text(2);
        r.t = q.real(3);
        out.push_back(std::move(r));
    }
    Statement v(db_, "SELECT name, value FROM refit_values WHERE refit_id = ? ORDER BY idx", path_);
    for (std::size_t i = 0; i < out.size(); ++i) {
        v.bind(1, ids[i]);
        while (v.step()) out[i].hyperparameters.emplace_back(v.text(0), v.real(1));
        v.run();
    }
    return out;
}

std::vector<Event> Journal::events(std::int64_t run_id) const {
    std::lock_guard<std::recursive_mutex> lock(m_);
    std::vector<Event> out;
    Statement q(db_, "SELECT t, state, message FROM events WHERE run_id = ? ORDER BY rowid", path_);
    q.bind(1, run_id);
    while (q.step()) out.push_back({q.real(0), q.text(1), q.text(2)});
    return out;
}

std::vector<BeamImage> Journal::images(std::int64_t run_id) const {
    std::lock_guard<std::recursive_mutex> lock(m_);
    std::vector<BeamImage> out;
    Statement q(db_, "SELECT label, width, height, png FROM images WHERE run_id = ? ORDER BY label", path_);
    q.bind(1, run_id);
    while (q.step())
        out.push_back({q.text(0), static_cast<int>(q.integer(1)), static_cast<int>(q.integer(2)), q.blob(3)});
    return out;
}

bool Journal::intact() const {
    std::lock_guard<std::recursive_mutex> lock(m_);
    Statement q(db_, "PRAGMA integrity_check", path_);
    return q.step() && q.text(0) == "ok";
}

}  // namespace alignd::daemon
