#include "tests/support/subprocess.h"

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>

namespace alignd::test {

std::string binary(const std::string& relative) {
    return std::string(ALIGND_BINARY_DIR) + "/" + relative;
}
std::string source(const std::string& relative) {
    return std::string(ALIGND_SOURCE_DIR) + "/" + relative;
}

std::string read_file(const std::string& path) {
    std::ifstream in(path);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
}

std::string scratch_dir(const std::string& name) {
    std::random_device rd;
    const auto dir = std::filesystem::path(ALIGND_BINARY_DIR) / "test-scratch" /
                     (name + "-" + std::to_string(::getpid()) + "-" + std::to_string(rd()));
    std::filesystem::remove_all(dir);
    std::filesystem::create_directories(dir);
    return dir.string();
}

}  // namespace alignd::test
