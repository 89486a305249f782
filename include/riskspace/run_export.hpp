// A run folder as an MCAP file with Foxglove's well-known schemas, JSON-encoded (docs/mcap.md): what
// `riskspace export RUN --mcap FILE` writes, for Foxglove, Lichtblick and Rerun.
//
//   /robot/bodies        foxglove.SceneUpdate      the robot's collision bodies (capsule = cylinder + two spheres)
//   /people/bodies       foxglove.SceneUpdate      each person's bodies as placed (a body not seen: deleted)
//   /environment/bodies  foxglove.SceneUpdate      the other environment bodies
//   /tf                  foxglove.FrameTransforms  world -> each robot link
//   /risk/pairs          foxglove.SceneUpdate      the active pairs' witness lines, coloured by r_+ (green 0, red 1)
//   /series/<group>      riskspace.series.<group>  timeseries.csv's numbers, one topic per plot group
//   /summary, /run       riskspace.summary, riskspace.run   summary.json and run.json, once at the start
#pragma once

#include <cstdint>
#include <map>
#include <string>

namespace riskspace {

struct McapExportOptions {
  /// [Hz] Scene topics (bodies, /tf, witness lines) at most this often, on every k-th logged row (k =
  /// round(log rate / scene_rate), at least 1) and the last: a viewer draws at about 60 Hz, and a scene
  /// message is some 15 kB (a person of 17 capsules). 0: every row. The series topics have every row.
  double scene_rate_hz = 50.0;
};

struct McapExportResult {
  std::size_t rows = 0;                               ///< timeseries.csv rows exported (every one on the series topics)
  std::size_t scene_rows = 0;                         ///< the rows on the scene topics
  std::size_t scene_stride = 1;                       ///< every scene_stride-th row (and the last)
  std::uint64_t messages = 0;
  std::uint32_t chunks = 0;
  std::uintmax_t bytes = 0;                           ///< the file's size
  std::map<std::string, std::uint64_t> per_topic;     ///< messages per topic
  std::map<std::string, std::string> schema_of;       ///< each topic's schema name
};

/// Writes the run folder `run_dir` (riskspace run, riskspace live) as the MCAP file `mcap_file`: one
/// message per logged row on every series topic and per scene row (options.scene_rate_hz) on every scene
/// topic, at the row's simulated time (t s = t·10⁹ ns log and publish time). InputError for a damaged run
/// folder (readRunFolder's), a scene rate that is negative or not finite, or a file that cannot be written.
McapExportResult exportRunToMcap(const std::string& run_dir, const std::string& mcap_file, const McapExportOptions& options = {});

/// The series topics' groups: each numeric column of timeseries.csv (but the bodies' columns, which are
/// the scene topics) in exactly one group. `column`'s group name, "" for a body column.
std::string seriesGroupOf(const std::string& column);

}  // namespace riskspace
