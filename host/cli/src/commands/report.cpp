// thermomap report: the inspection report of a run folder (HTML and PDF) for a client.
#include <cstdio>

#include "cli/commands.hpp"
#include "gpu/context.hpp"
#include "host/report.hpp"

namespace thermomap::host {
namespace {

struct ReportArgs {
  std::string run, compare, out, title = "Thermal inspection report", site, severity, chromium;
  bool noPdf = false;
};

}  // namespace

Command addReportCommand(CLI::App& app, const GlobalOptions& options) {
  auto args = std::make_shared<ReportArgs>();
  Command c;
  c.app = app.add_subcommand("report", "Write the inspection report of a run folder: index.html and report.pdf");
  CLI::App& s = *c.app;
  s.add_option("run", args->run, "run folder of thermomap map")->required();
  s.add_option("--compare", args->compare, "an earlier run of the same site: what is new, gone or changed");
  s.add_option("--title", args->title, "the report's title")->capture_default_str();
  s.add_option("--site", args->site, "the site's name, as the client knows it");
  s.add_option("--severity", args->severity, "severity classes YAML (hot/cold: [{from_k, class}]; default in docs/report.md)");
  s.add_option("--chromium", args->chromium, "Chromium to print the PDF with (default: $THERMOMAP_CHROMIUM, else PATH)");
  s.add_flag("--no-pdf", args->noPdf, "write the HTML only");
  s.add_option("--out", args->out, "output folder (index.html, report.pdf, images/)")->required();
  c.run = [&options, args] {
    const ReportArgs& a = *args;
    ReportOptions o;
    o.run = a.run;
    o.compare = a.compare;
    o.out = a.out;
    o.title = a.title;
    o.site = a.site;
    o.chromium = a.chromium;
    o.pdf = !a.noPdf;
    if (!a.severity.empty()) o.severity = readSeverityYaml(a.severity);
    gpu::Context context(options.gpu);
    const ReportResult r = writeReport(context, o);
    for (const std::string& note : r.notes) std::fprintf(stderr, "report: %s\n", note.c_str());
    std::printf("report: %zu anomalies -> %s%s%s\n", r.anomalies, r.html.c_str(), r.pdf ? " and " : "",
                r.pdf ? r.pdf->c_str() : "");
    return 0;
  };
  return c;
}

}  // namespace thermomap::host
