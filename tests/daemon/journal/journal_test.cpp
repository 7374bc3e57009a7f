#include <catch2/catch.hpp>

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>

#include "daemon/journal/export.h"
#include "daemon/journal/journal.h"
#include "daemon/journal/sha256.h"
#include "tests/support/subprocess.h"

using namespace alignd::daemon;

namespace {

RunInfo kb_run() {
    RunInfo r;
    r.problem = "kb";
    r.config_path = "/etc/alignd/kb.yaml";
    r.config_text = "beamline: KB\nprefix: \"BL:ALIGN:\"\n";
    r.dofs = {"kbv_pitch", "kbv_trans"};
    r.units = {"mrad", "mm"};
    r.snapshot = {0.1, -0.2};
    r.lower = {-0.5, -1.0};
    r.upper = {0.5, 1.0};
    r.objectives = {"flux", "sigma_x"};
    return r;
}

Sample sample_at(std::int64_t run, int seq) {
    Sample s;
    s.run_id = run;
    s.seq = seq;
    s.batch = seq / 4;
    s.phase = seq < 8 ? "init" : "optimize";
    s.setpoints = {0.01 * seq, -0.02 * seq};
    s.readbacks = {0.01 * seq + 1e-4, -0.02 * seq - 1e-4};
    s.outputs = {{"flux", 1000.0 + seq}, {"sigma_x", 2.5}};
    s.image = {{"cx", 320.5}, {"peak", 4000.0}};
    s.valid = seq % 5 != 3;
    s.reason = s.valid ? "" : "no beam: flux below 1000";
    if (s.valid) s.fitness = std::log(1000.0 + seq);
    s.t_requested = 1.7e9 + seq;
    s.t_arrived = s.t_requested + 0.5;
    s.t_measured = s.t_arrived + 0.1;
    return s;
}

}  // namespace

TEST_CASE("SHA-256 of the configuration text matches the FIPS 180-4 test vectors") {
    CHECK(sha256_hex("") == "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
    CHECK(sha256_hex("abc") == "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
    CHECK(sha256_hex("abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq") ==
          "248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1");
}

TEST_CASE("The journal keeps runs, the exact config, samples, refits, events and images") {
    const auto dir = alignd::test::scratch_dir("journal");
    std::int64_t id = 0;
    {
        Journal j(dir + "/journal.sqlite");
        id = j.begin_run(kb_run());
        for (int i = 0; i < 12; ++i) j.record_sample(sample_at(id, i));
        j.record_refit({id, 12, "flux", {{"lengthscale_0", 0.3}, {"outputscale", 1.2}, {"noise", 1e-3}}, 0});
        j.record_event(id, {0, "Sampling", "initial samples: 8"});
        j.record_image(id, {"start", 2, 1, {0x89, 'P', 'N', 'G'}});
        j.end_run(id, "converged", "plateau");
    }
    Journal j(dir + "/journal.sqlite");
    REQUIRE(j.runs().size() == 1);
    const RunInfo r = j.run(id);
    CHECK(r.config_text == kb_run().config_text);
    // A single file: the hash frames its text with its length (config_hash()).
    REQUIRE(r.config_files.size() == 1);
    CHECK(r.config_files[0].path == kb_run().config_path);
    CHECK(r.config_files[0].text == kb_run().config_text);
    CHECK(r.config_hash ==
          sha256_hex(std::to_string(kb_run().config_text.size()) + "\n" + kb_run().config_text));
    CHECK(r.dofs == kb_run().dofs);
    CHECK(r.units == kb_run().units);
    CHECK(r.snapshot == kb_run().snapshot);
    CHECK(r.lower == kb_run().lower);
    CHECK(r.upper == kb_run().upper);
    CHECK(r.objectives == kb_run().objectives);
    CHECK(r.status == "converged");
    CHECK(r.ended > 0);
    CHECK_FALSE(j.interrupted_run());
    const auto samples = j.samples(id);
    REQUIRE(samples.size() == 12);
    for (int i = 0; i < 12; ++i) {
        const Sample want = sample_at(id, i);
        CHECK(samples[i].seq == i);
        CHECK(samples[i].setpoints == want.setpoints);
        CHECK(samples[i].readbacks == want.readbacks);
        CHECK(samples[i].outputs == want.outputs);
        CHECK(samples[i].image == want.image);
        CHECK(samples[i].valid == want.valid);
        CHECK(samples[i].reason == want.reason);
        CHECK(samples[i].fitness.has_value() == want.fitness.has_value());
        CHECK(samples[i].t_measured == want.t_measured);
    }
    REQUIRE(j.refits(id).size() == 1);
    CHECK(j.refits(id)[0].hyperparameters[1].first == "outputscale");
    CHECK(j.events(id).at(0).state == "Sampling");
    CHECK(j.images(id).at(0).png.size() == 4);
    CHECK_THROWS_AS(j.run(id + 1), JournalError);
}

TEST_CASE("A run left in state running is reported as interrupted") {
    const auto dir = alignd::test::scratch_dir("journal");
    Journal j(dir + "/journal.sqlite");
    const auto a = j.begin_run(kb_run());
    j.end_run(a, "stopped", "operator");
    const auto b = j.begin_run(kb_run());
    REQUIRE(j.interrupted_run());
    CHECK(j.interrupted_run()->id == b);
}

TEST_CASE("A journal writer killed with SIGKILL mid-write loses no committed sample") {
    const auto dir = alignd::test::scratch_dir("journal-kill");
    const std::string db = dir + "/journal.sqlite";
    int fds[2];
    REQUIRE(::pipe(fds) == 0);
    const pid_t child = ::fork();
    REQUIRE(child >= 0);
    if (child == 0) {
        ::close(fds[0]);
        try {
            Journal j(db);
            const auto id = j.begin_run(kb_run());
            for (int i = 0;; ++i) {
                j.record_sample(sample_at(id, i));
                // Reported only after record_sample returned: this sample is committed.
                if (::write(fds[1], &i, sizeof i) != sizeof i) ::_exit(3);
            }
        } catch (...) {
            ::_exit(2);
        }
    }
    ::close(fds[1]);
    int last = -1, got = 0;
    while (last < 40 && ::read(fds[0], &got, sizeof got) == sizeof got) last = got;
    ::kill(child, SIGKILL);
    while (::read(fds[0], &got, sizeof got) == sizeof got) last = got;
    ::close(fds[0]);
    int status = 0;
    ::waitpid(child, &status, 0);
    REQUIRE(WIFSIGNALED(status));
    REQUIRE(last >= 40);

    Journal j(db);
    CHECK(j.intact());
    const auto run = j.interrupted_run();
    REQUIRE(run);
    const auto samples = j.samples(run->id);
    REQUIRE(static_cast<int>(samples.size()) >= last + 1);
    for (int i = 0; i <= last; ++i) {
        CHECK(samples[i].seq == i);
        CHECK(samples[i].readbacks == sample_at(run->id, i).readbacks);
        CHECK(samples[i].outputs.size() == 2);
    }
}

TEST_CASE("Export writes one CSV row per sample and JSON holding the run and its samples") {
    const auto dir = alignd::test::scratch_dir("journal-export");
    Journal j(dir + "/journal.sqlite");
    const auto id = j.begin_run(kb_run());
    for (int i = 0; i < 5; ++i) j.record_sample(sample_at(id, i));
    const std::string csv = export_csv(j, id);
    CHECK(std::count(csv.begin(), csv.end(), '\n') == 6);
    CHECK_THAT(
        csv, Catch::StartsWith("seq,batch,phase,valid,reason,fitness,t_requested,t_arrived,t_measured,"
                               "setpoint:kbv_pitch,setpoint:kbv_trans,readback:kbv_pitch,readback:kbv_trans,"
                               "output:flux,output:sigma_x,image:cx,image:peak\n"));
    CHECK_THAT(csv, Catch::Contains("3,0,init,0,no beam: flux below 1000,,"));
    const std::string json = export_json(j, id);
    CHECK_THAT(json, Catch::Contains("\"config_text\":\"beamline: KB\\nprefix: \\\"BL:ALIGN:\\\"\\n\""));
    CHECK_THAT(json, Catch::Contains(
                         "\"config_files\":[{\"path\":\"/etc/alignd/kb.yaml\",\"text\":\"beamline: KB\\n"));
    CHECK_THAT(json, Catch::Contains("\"outputs\":{\"flux\":1004,\"sigma_x\":2.5}"));
    CHECK_THAT(json, Catch::Contains("\"fitness\":null"));
}

TEST_CASE("Refits written together round-trip with every model's named hyperparameters, in order") {
    const auto dir = alignd::test::scratch_dir("journal-refits");
    std::int64_t id = 0;
    const std::vector<Refit> first = {
        {0,
         8,
         "flux",
         {{"log_lengthscale_0", -1.25}, {"log_outputscale", 0.5}, {"fit_objective", -3.5}},
         1.7e9},
        {0, 8, "sigma_x", {{"log_lengthscale_0", 0.125}, {"log_noise", -9.0}}, 1.7e9},
        {0, 8, "validity/class0", {{"log_lengthscale_0", 2.0}}, 1.7e9}};
    {
        Journal j(dir + "/journal.sqlite");
        id = j.begin_run(kb_run());
        std::vector<Refit> rows = first;
        for (auto& r : rows) r.run_id = id;
        j.record_refits(rows);
        j.record_refits({{id, 9, "flux", {{"log_lengthscale_0", -1.0}}, 1.7e9 + 1}});
        j.record_refits({});  // nothing refit: nothing written
    }
    Journal j(dir + "/journal.sqlite");
    const auto got = j.refits(id);
    REQUIRE(got.size() == 4);
    for (std::size_t i = 0; i < first.size(); ++i) {
        CHECK(got[i].run_id == id);
        CHECK(got[i].samples == 8);
        CHECK(got[i].model == first[i].model);
        CHECK(got[i].hyperparameters == first[i].hyperparameters);
        CHECK(got[i].t == first[i].t);
    }
    CHECK(got[3].samples == 9);
    CHECK(got[3].hyperparameters == Named{{"log_lengthscale_0", -1.0}});
    CHECK(j.refits(id + 1).empty());
    const std::string json = export_json(j, id);
    CHECK_THAT(json, Catch::Contains("\"model\":\"sigma_x\""));
    CHECK_THAT(json, Catch::Contains("\"log_noise\":-9"));
}
