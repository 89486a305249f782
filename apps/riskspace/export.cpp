// `riskspace export RUN --mcap FILE`: a run folder as an MCAP file for Foxglove, Lichtblick and Rerun
// (docs/mcap.md; the writer: riskspace/run_export.hpp).
#include <cstdio>
#include <memory>
#include <string>

#include "commands.hpp"
#include "riskspace/errors.hpp"
#include "riskspace/format.hpp"
#include "riskspace/run_export.hpp"

namespace riskspace::cli {

void addExportCommand(CLI::App& app) {
  auto dir = std::make_shared<std::string>();
  auto mcap = std::make_shared<std::string>();
  auto quiet = std::make_shared<bool>(false);
  auto options = std::make_shared<McapExportOptions>();
  CLI::App* cmd = app.add_subcommand("export", "A run folder as an MCAP file (Foxglove, Lichtblick, Rerun: docs/mcap.md)");
  cmd->add_option("run", *dir, "run folder (written by `riskspace run` or `riskspace live`)")->required();
  cmd->add_option("--mcap", *mcap, "the MCAP file to write")->required();
  cmd->add_option("--scene-rate", options->scene_rate_hz,
                  "[Hz] bodies, link frames and witness lines at most this often (default 50; 0: every logged row); "
                  "the time series have every row");
  cmd->add_flag("-q,--quiet", *quiet, "print only the file's name");
  cmd->callback([dir, mcap, quiet, options] {
    const McapExportResult r = exportRunToMcap(*dir, *mcap, *options);
    std::printf("mcap: %s (%s MB; %llu messages in %u chunks; %zu samples, the scene at every %zu-th)\n", mcap->c_str(),
                formatFixed(static_cast<double>(r.bytes) / 1e6, 2).c_str(), static_cast<unsigned long long>(r.messages), r.chunks,
                r.rows, r.scene_stride);
    if (*quiet) return;
    for (const auto& [topic, n] : r.per_topic)
      std::printf("  %-22s %-26s %llu\n", topic.c_str(), r.schema_of.at(topic).c_str(), static_cast<unsigned long long>(n));
  });
}

}  // namespace riskspace::cli
