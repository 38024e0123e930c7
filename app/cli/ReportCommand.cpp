// quadscan-cli report: a self-contained HTML scan report of a session directory (core/report/HtmlReport.h).

#include "app/cli/Args.h"
#include "app/cli/Commands.h"
#include "app/cli/ProgressBar.h"

#include "core/common/Error.h"
#include "core/common/Json.h"
#include "core/report/HtmlReport.h"

#include <chrono>
#include <ctime>
#include <iostream>

namespace qs::cli {
namespace {

using Clock = std::chrono::steady_clock;

std::string utcNow() {
    const std::time_t t = std::time(nullptr);
    std::tm tm{};
    gmtime_r(&t, &tm);
    char b[32];
    std::strftime(b, sizeof b, "%Y-%m-%d %H:%M:%S UTC", &tm);
    return b;
}

int run(const std::vector<std::string>& args) {
    const Args a(args, {"out", "probes", "registration", "title"}, {"json"});
    if (a.positionals().size() != 1) throw UsageError("report needs exactly one SESSION_DIR (as written by `scan --out DIR`)");
    const auto out = a.value("out");
    if (!out) throw UsageError("--out REPORT.html is required");
    const bool json = a.flag("json");
    const auto t0 = Clock::now();
    ProgressBar bar(!json);
    SessionReport rep = loadSessionReport(a.positionals()[0], &bar);
    bar.finish();
    if (auto p = a.value("probes")) rep.probes = readProbeCsv(*p);
    if (auto r = a.value("registration")) {
        rep.registration = Json::parseFile(*r);
        if (!rep.registration.isObject() && !rep.registration.isArray())
            throw FormatError(*r, "", "expected the JSON object `register --json` prints, or an array of them");
    }
    HtmlReportParams hp;
    hp.title = a.valueOr("title", hp.title);
    hp.generatedAt = utcNow();
    writeHtmlReport(rep, *out, hp);
    const double ms = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
    std::size_t valid = 0, gapKnots = 0;
    for (const auto& p : rep.passes) {
        const CoverageStats c = coverageStats(p.grid);
        valid += c.valid;
        gapKnots += c.gapKnots;
    }
    if (json) {
        Json j = Json::object();
        j.set("session", rep.directory);
        j.set("output", *out);
        j.set("meshes", rep.passes.size());
        j.set("valid_knots", valid);
        j.set("gap_knots", gapKnots);
        j.set("probes", rep.probes.size());
        j.set("time_ms", ms);
        std::cout << j.dump() << std::endl;
    } else {
        std::cerr << rep.directory << ": " << rep.passes.size() << " meshes, " << valid << " valid knots, " << gapKnots
                  << " gap knots -> " << *out << " (" << ms << " ms)\n";
    }
    return 0;
}

}  // namespace

QS_CLI_COMMAND("report", "report SESSION_DIR --out REPORT.html [--probes P.csv] [--registration R.json] [--title TEXT] [--json]", run);

}  // namespace qs::cli
