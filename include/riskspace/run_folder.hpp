// The run folder of `riskspace run` (file formats: docs/scenarios.md): RunWriter writes it as a simulation
// runs, readRunFolder reads it back.
//
//   DIR/timeseries.csv  one row per logged sample (columns: timeSeriesColumns)
//   DIR/pairs.csv       the active pairs of each logged sample, with their witness points (columns: pairsColumns)
//   DIR/summary.json    the run's summary
//   DIR/run.json        what the run was: robot, dof names, pairs, environment bodies, rates
//   DIR/scenario.yaml   the scenario as run (overrides applied)
#pragma once

#include <cstddef>
#include <fstream>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "riskspace/simulator.hpp"

namespace riskspace {

// ---- the columns ---------------------------------------------------------------------------------------

/// timeseries.csv's columns, in order, for a robot with these dofs and environment bodies with these
/// names: t, status, region, ..., ref_z, then q_<dof>, qd_<dof>, qdd_<dof> for every dof, then
/// <body>_visible, <body>_ax ... <body>_bz for every body. What RunWriter writes and readRunFolder expects.
std::vector<std::string> timeSeriesColumns(const std::vector<std::string>& dof_names, const std::vector<std::string>& body_names);
/// The columns of timeseries.csv that hold words, not numbers: `status` (controlStatusName) and `region`
/// (regionName).
bool isWordColumn(const std::string& column);
/// A sample's numbers in the order of timeSeriesColumns, leaving out the word columns (appended to `out`).
void timeSeriesNumbers(const Sample& sample, std::vector<double>& out);
/// pairs.csv's columns, in order: t, pair, r_plus, distance, ax, ay, az, bx, by, bz.
std::vector<std::string> pairsColumns();

// ---- writing -------------------------------------------------------------------------------------------

class RunWriter : public SimulationObserver {
 public:
  /// Creates `dir` (and parents); InputError when it cannot (a file of that name, a name too long, no
  /// permission). `scenario_text`: written as scenario.yaml.
  RunWriter(const std::string& dir, const std::string& scenario_text);
  ~RunWriter() override;

  void onStart(const SimulationConfig& config, const RiskSpace& space) override;
  void onSample(const Sample& s) override;
  void onPairs(const std::vector<PairSample>& pairs) override;
  void onFinish(const SimulationSummary& summary) override;

  const std::string& dir() const { return dir_; }

  /// For a run that failed before its end: removes the files this writer wrote, and the folder when it
  /// created it and nothing else is in it, so that no half-written run folder is left.
  void discard() noexcept;

 private:
  std::string dir_, scenario_text_;
  bool created_ = false;
  std::ofstream ts_, pairs_;
  size_t bodies_ = 0;
  int dof_ = 0;
};

/// summary.json's text for a summary.
std::string summaryJson(const SimulationSummary& s);

// ---- reading -------------------------------------------------------------------------------------------

/// run.json: what the run was.
struct RunInfo {
  std::string scenario, source;
  std::string scenario_dir;  ///< where the scenario's relative paths start (may be empty)
  std::string robot, robot_source;
  std::vector<std::string> dof_names;
  std::string plant, controller;
  Rates rates;
  double duration_s = 0, cartesian_buffer_m = 0, joint_buffer_rad = 0, sigma_threshold = 0;
  struct Pair {
    std::string name, kind;  ///< kind: pairKindName
    double buffer = 0;
  };
  std::vector<Pair> pairs;  ///< every pair of the risk space; PairSample::pair indexes it
  struct ExcludedPair {
    std::string a, b, reason;
  };
  std::vector<ExcludedPair> excluded_pairs;
  struct Body {
    std::string name, kind;  ///< kind: shapeKindName
    bool fixed = false;
  };
  std::vector<Body> environment;
  struct Human {
    std::string name, file, format;
    long frames = 0;
    double recording_s = 0, start_s = 0, end_s = 0;
    std::vector<std::string> segments, notes;
  };
  std::vector<Human> humans;
  struct LinkBodies {
    std::string link, protection;  ///< protection: linkProtection (urdf.hpp)
  };
  std::vector<LinkBodies> links;  ///< every robot link and what protects it
  std::vector<std::string> warnings;  ///< the scenario loader's warnings (placement checks); absent in older run folders: empty
};

/// timeseries.csv by column: every numeric column as one value per row (an empty cell is NaN; "inf",
/// "-inf" and "nan" read as such), and the word columns typed.
class TimeSeries {
 public:
  TimeSeries() = default;
  /// `columns`: the header, in order; `values`: one vector per numeric column (the columns that are not
  /// words, in header order), each of `status.size()` rows.
  TimeSeries(std::string source, std::vector<std::string> columns, std::vector<std::vector<double>> values,
             std::vector<ControlStatus> status, std::vector<Region> region);

  const std::string& source() const { return source_; }             ///< the file read
  const std::vector<std::string>& columns() const { return columns_; }  ///< every column, in the file's order
  size_t rows() const { return status_.size(); }
  /// Whether there is a numeric column of this name.
  bool has(const std::string& column) const { return index_.count(column) > 0; }
  /// The numeric column of this name; InputError naming the file and the column when there is none.
  const std::vector<double>& operator[](const std::string& column) const;
  const std::vector<ControlStatus>& status() const { return status_; }  ///< the `status` column
  const std::vector<Region>& region() const { return region_; }         ///< the `region` column

 private:
  std::string source_;
  std::vector<std::string> columns_;
  std::vector<std::vector<double>> values_;
  std::map<std::string, size_t> index_;
  std::vector<ControlStatus> status_;
  std::vector<Region> region_;
};

/// A run folder as read back.
struct RunFolder {
  std::string dir;
  RunInfo run;                  ///< run.json
  SimulationSummary summary;    ///< summary.json (a `null` distance or margin reads as inf, `null` first_s of a safety count as -1, a `null` metrics.to_s as inf, other `null`s as NaN)
  std::string scenario_yaml;    ///< scenario.yaml, as written
  TimeSeries series;            ///< timeseries.csv
  /// pairs.csv, row by row; none when the run did not record pairs (`output.pairs: false`).
  std::optional<std::vector<PairSample>> pairs;
};

/// Reads the run folder `dir` written by RunWriter. InputError naming the file, the line and the column
/// or key for a missing or damaged file: a JSON syntax error, a missing key or one of the wrong type, a
/// CSV header that is not the run's columns (timeSeriesColumns of run.json's dof_names and environment;
/// pairsColumns), a row with too few or too many fields, a cell that is not a number (or not a status, a
/// region, a pair index of run.json's pairs).
RunFolder readRunFolder(const std::string& dir);

}  // namespace riskspace
