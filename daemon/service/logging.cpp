#include "daemon/service/logging.h"

#include <cstdlib>

#include <spdlog/pattern_formatter.h>
#include <spdlog/sinks/basic_file_sink.h>
#include <spdlog/sinks/stdout_sinks.h>

#include "core/error.h"

namespace alignd::daemon {
namespace {

// sd-daemon(3) priority prefixes: journald maps "<3>" to err, "<4>" warning, "<6>" info, "<7>" debug.
class SyslogPriority final : public spdlog::custom_flag_formatter {
public:
    void format(const spdlog::details::log_msg& msg, const std::tm&, spdlog::memory_buf_t& dest) override {
        const char* p = "<6>";
        switch (msg.level) {
            case spdlog::level::critical:
                p = "<2>";
                break;
            case spdlog::level::err:
                p = "<3>";
                break;
            case spdlog::level::warn:
                p = "<4>";
                break;
            case spdlog::level::info:
                p = "<6>";
                break;
            default:
                p = "<7>";
                break;
        }
        dest.append(p, p + 3);
    }
    std::unique_ptr<custom_flag_formatter> clone() const override {
        return std::make_unique<SyslogPriority>();
    }
};

}  // namespace

bool under_systemd() {
    const char* js = std::getenv("JOURNAL_STREAM");
    const char* inv = std::getenv("INVOCATION_ID");
    return (js && *js) || (inv && *inv);
}

std::string console_pattern(bool systemd) {
    return systemd ? "%*%-5l %v" : "%Y-%m-%d %H:%M:%S.%e %-5l %v";
}

std::shared_ptr<spdlog::logger> make_logger(const LogOptions& options, const std::string& name) {
    std::vector<spdlog::sink_ptr> sinks;
    auto console = std::make_shared<spdlog::sinks::stderr_sink_mt>();
    auto formatter = std::make_unique<spdlog::pattern_formatter>();
    formatter->add_flag<SyslogPriority>('*').set_pattern(console_pattern(options.systemd));
    console->set_formatter(std::move(formatter));
    sinks.push_back(console);
    if (!options.file.empty()) {
        try {
            auto file = std::make_shared<spdlog::sinks::basic_file_sink_mt>(options.file);
            file->set_pattern("%Y-%m-%d %H:%M:%S.%e %-5l %v");
            sinks.push_back(file);
        } catch (const spdlog::spdlog_ex& e) {
            throw Error("log file " + options.file + ": " + e.what());
        }
    }
    auto logger = std::make_shared<spdlog::logger>(name, sinks.begin(), sinks.end());
    const auto level = spdlog::level::from_str(options.level);
    if (level == spdlog::level::off && options.level != "off")
        throw InvalidInput("log level '" + options.level + "': use trace, debug, info, warn or error");
    logger->set_level(level);
    logger->flush_on(spdlog::level::info);
    return logger;
}

}  // namespace alignd::daemon
