#include <fstream>

#include "daemon/report/report.h"

namespace alignd::daemon {

void write_report(const Journal& journal, std::int64_t run_id, const std::filesystem::path& html) {
    const RunInfo run = journal.run(run_id);
    const auto samples = journal.samples(run_id);
    const std::string text =
        render_report(run, samples, journal.images(run_id), journal.events(run_id), model_view(run, samples));
    if (html.has_parent_path()) std::filesystem::create_directories(html.parent_path());
    const auto tmp = html.string() + ".tmp";
    {
        std::ofstream f(tmp);
        f << text;
        if (!f) throw Error("cannot write " + tmp);
    }
    std::filesystem::rename(tmp, html);
}

}  // namespace alignd::daemon
