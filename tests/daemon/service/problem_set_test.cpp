#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>

#include "daemon/journal/journal.h"
#include "daemon/service/problem_set.h"
#include "tests/support/subprocess.h"

using namespace alignd::daemon;
namespace fs = std::filesystem;

namespace {

using alignd::test::read_file;

// The kb4 example with its shared site file, copied so the test can edit the included file.
std::string copy_kb4(const std::string& dir) {
    fs::create_directories(dir + "/site");
    fs::copy_file(alignd::test::source("config/examples/site/twin-common.yaml"),
                  dir + "/site/twin-common.yaml", fs::copy_options::overwrite_existing);
    fs::copy_file(alignd::test::source("config/examples/twin-kb4.yaml"), dir + "/kb4.yaml",
                  fs::copy_options::overwrite_existing);
    return dir + "/kb4.yaml";
}

}  // namespace

TEST_CASE("A run journals the text of every file its configuration includes and the hash covers them all") {
    const std::string dir = alignd::test::scratch_dir("problem-set-include");
    const std::string main = copy_kb4(dir + "/conf");
    const std::string site = dir + "/conf/site/twin-common.yaml";

    const ProblemSet before = load_problems({main}, {});
    REQUIRE(before.size() == 1);
    const LoadedProblem& p = *before.front();
    REQUIRE(p.files.size() == 2);
    CHECK(p.files[0].text == read_file(main));
    CHECK(p.files[1].text == read_file(site));
    CHECK(p.files[1].path.find("twin-common.yaml") != std::string::npos);
    CHECK(p.text == read_file(main));
    CHECK(p.hash == config_hash(p.files));

    std::int64_t id = 0;
    {
        Journal j(dir + "/journal.sqlite");
        RunInfo info;
        info.problem = p.name;
        info.config_path = p.path;
        info.config_text = p.text;
        info.config_files = p.files;
        info.config_hash = p.hash;
        id = j.begin_run(info);
    }
    const Journal j(dir + "/journal.sqlite");
    const RunInfo r = j.run(id);
    REQUIRE(r.config_files.size() == 2);
    CHECK(r.config_files[0].text == read_file(main));
    CHECK(r.config_files[1].text == read_file(site));
    CHECK(r.config_hash == p.hash);

    // Only the included file changes (a comment): the top-level text is the same, the hash is not.
    std::ofstream(site, std::ios::app) << "# edited after the run\n";
    const ProblemSet after = load_problems({main}, {});
    CHECK(after.front()->text == p.text);
    CHECK(after.front()->files[1].text != p.files[1].text);
    CHECK(after.front()->hash != p.hash);
    CHECK(after.front()->hash == config_hash(after.front()->files));
}

TEST_CASE("The configuration hash changes with any file or their order or a boundary between files") {
    const std::vector<ConfigFile> ab{{"a.yaml", "x: 1\n"}, {"b.yaml", "y: 2\n"}};
    CHECK(config_hash(ab) == config_hash({{"elsewhere/a.yaml", "x: 1\n"}, {"elsewhere/b.yaml", "y: 2\n"}}));
    CHECK(config_hash(ab) != config_hash({{"a.yaml", "x: 1\n"}, {"b.yaml", "y: 3\n"}}));
    CHECK(config_hash(ab) != config_hash({{"b.yaml", "y: 2\n"}, {"a.yaml", "x: 1\n"}}));
    CHECK(config_hash(ab) != config_hash({{"a.yaml", "x: 1\ny: 2\n"}}));
    CHECK(config_hash(ab) != config_hash({{"a.yaml", "x: 1\n"}}));
}
