// docs/scenarios.md is the reference of the scenario format and of the run outputs; this test keeps it
// honest:
//   - every ```yaml block is a complete scenario that loads and runs briefly, unless the line before it is
//     <!-- fragment --> (not loaded) or <!-- error [--set KEY=VALUE ...] --> (must throw InputError; when
//     the next fenced block is ```text starting with "error: ", its first line is the exact message for a
//     file named broken.yaml);
//   - every key of src/scenario.cpp's checkKeys lists (and the pose keys of src/robot_yaml.cpp), and every
//     choice the loader knows, is on the page in backticks;
//   - every column of timeseries.csv and pairs.csv and every key of summary.json and run.json, as written by
//     a short real run, and every column of the sweep's sweep.csv, is on the page in backticks (per-dof and
//     per-body columns as the patterns `q_<joint>`, `<body>_ax`, ...; nested JSON keys as `a.b`, keys of
//     list elements as `a[].b`).
#include <gtest/gtest.h>

#include <cctype>
#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <unistd.h>
#include <vector>

#include "riskspace/errors.hpp"
#include "riskspace/human_recording.hpp"
#include "riskspace/mujoco_plant.hpp"
#include "riskspace/run_folder.hpp"
#include "riskspace/scenario.hpp"
#include "riskspace/simulator.hpp"

namespace {

namespace fs = std::filesystem;
using namespace riskspace;

const std::string kSource = RISKSPACE_SOURCE_DIR;
const std::string kDocPath = kSource + "/docs/scenarios.md";

std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

const std::string& doc() {
  static const std::string text = slurp(kDocPath);
  return text;
}

bool documented(const std::string& token) { return doc().find("`" + token + "`") != std::string::npos; }

void expectDocumented(const std::string& token, const std::string& what) {
  EXPECT_TRUE(documented(token)) << what << " `" << token << "` is not documented (in backticks) in docs/scenarios.md";
}

std::string trim(const std::string& s) {
  const size_t b = s.find_first_not_of(" \t\r");
  if (b == std::string::npos) return "";
  const size_t e = s.find_last_not_of(" \t\r");
  return s.substr(b, e - b + 1);
}

// ---- fenced blocks ------------------------------------------------------------------------------------

struct Block {
  std::string lang, text, marker;  // marker: the HTML comment on the last non-empty line before the fence
  int line = 0;                    // of the opening fence, 1-based
};

std::vector<Block> fencedBlocks(const std::string& md) {
  std::vector<Block> blocks;
  std::istringstream in(md);
  std::string line, last_nonempty;
  int n = 0;
  Block* open = nullptr;
  while (std::getline(in, line)) {
    ++n;
    if (open) {
      if (line.rfind("```", 0) == 0) open = nullptr;
      else open->text += line + "\n";
      continue;
    }
    if (line.rfind("```", 0) == 0) {
      Block b;
      b.lang = trim(line.substr(3));
      b.line = n;
      const std::string prev = trim(last_nonempty);
      if (prev.rfind("<!--", 0) == 0) b.marker = prev;
      blocks.push_back(b);
      open = &blocks.back();
      continue;
    }
    if (!trim(line).empty()) last_nonempty = line;
  }
  return blocks;
}

// "<!-- error --set a.b=1 --set c=[1, 2] -->" -> {{"a.b", "1"}, {"c", "[1, 2]"}}
riskspace::ScenarioOverrides markerOverrides(const std::string& marker) {
  riskspace::ScenarioOverrides out;
  std::string body = marker.substr(4, marker.size() - 4 - 3);  // inside <!-- -->
  size_t pos = body.find("--set ");
  while (pos != std::string::npos) {
    const size_t next = body.find("--set ", pos + 6);
    const std::string kv = trim(body.substr(pos + 6, next == std::string::npos ? std::string::npos : next - pos - 6));
    const size_t eq = kv.find('=');
    if (eq != std::string::npos) out.emplace_back(kv.substr(0, eq), kv.substr(eq + 1));
    pos = next;
  }
  return out;
}

TEST(ScenarioDocs, YamlBlocksLoad) {
  ASSERT_FALSE(doc().empty()) << "cannot read " << kDocPath;
  const std::vector<Block> blocks = fencedBlocks(doc());
  const std::string docs_dir = kSource + "/docs";
  int complete = 0, errors = 0, fragments = 0;
  for (size_t i = 0; i < blocks.size(); ++i) {
    const Block& b = blocks[i];
    if (b.lang != "yaml") continue;
    const std::string where = "docs/scenarios.md:" + std::to_string(b.line);
    const std::string marker = b.marker;
    if (marker == "<!-- fragment -->") {
      ++fragments;
      continue;
    }
    if (marker.rfind("<!-- error", 0) == 0 && marker.size() >= 14 && marker.compare(marker.size() - 3, 3, "-->") == 0) {
      ++errors;
      const riskspace::ScenarioOverrides overrides = markerOverrides(marker);
      std::string message;
      try {
        riskspace::loadScenarioString(b.text, "broken.yaml", docs_dir, overrides);
        ADD_FAILURE() << where << ": the block marked as an error loads without one";
        continue;
      } catch (const riskspace::InputError& e) {
        message = e.what();
      } catch (const std::exception& e) {
        ADD_FAILURE() << where << ": expected an InputError, got another exception: " << e.what();
        continue;
      }
      if (i + 1 < blocks.size() && blocks[i + 1].lang == "text" && blocks[i + 1].text.rfind("error: ", 0) == 0) {
        const std::string shown = blocks[i + 1].text.substr(0, blocks[i + 1].text.find('\n'));
        EXPECT_EQ(shown, "error: " + message) << where << ": the documented message (docs/scenarios.md:" << blocks[i + 1].line
                                              << ") is not the one the loader gives";
      }
      continue;
    }
    if (!marker.empty()) {
      ADD_FAILURE() << where << ": unknown marker '" << marker
                    << "' (expected <!-- fragment --> or <!-- error [--set KEY=VALUE ...] -->)";
      continue;
    }
    ++complete;
    try {
      const riskspace::SimulationConfig c = riskspace::loadScenarioString(b.text, where, docs_dir, {{"duration", "0.01"}});
      if (c.plant == riskspace::PlantKind::MuJoCo && !riskspace::haveMujoco()) continue;
      riskspace::simulate(c);
    } catch (const std::exception& e) {
      ADD_FAILURE() << where << ": a complete scenario block does not load and run: " << e.what();
    }
  }
  EXPECT_GE(complete, 1) << "no complete scenario in docs/scenarios.md";
  EXPECT_GE(errors, 1) << "no error example in docs/scenarios.md";
  EXPECT_GE(fragments, 1);
}

// ---- keys and choices of the loader ----------------------------------------------------------------------

// The string literals inside every `checkKeys({ ... })` of `code` from `from` on (only the first when `first`).
std::vector<std::string> checkKeysLiterals(const std::string& code, size_t from = 0, bool first = false) {
  std::vector<std::string> keys;
  static const std::regex literal("\"([^\"\\\\]*)\"");
  for (size_t pos = code.find("checkKeys({", from); pos != std::string::npos; pos = code.find("checkKeys({", pos + 1)) {
    const size_t open = pos + std::string("checkKeys(").size();
    const size_t close = code.find('}', open);
    if (close == std::string::npos) break;
    const std::string list = code.substr(open, close - open);
    for (std::sregex_iterator it(list.begin(), list.end(), literal), end; it != end; ++it) keys.push_back((*it)[1]);
    if (first) break;
  }
  return keys;
}

TEST(ScenarioDocs, EveryKeyTheLoaderAcceptsIsDocumented) {
  const std::string scenario_cpp = slurp(kSource + "/src/scenario.cpp");
  ASSERT_FALSE(scenario_cpp.empty()) << "cannot read src/scenario.cpp";
  std::set<std::string> keys;
  for (const auto& k : checkKeysLiterals(scenario_cpp)) keys.insert(k);
  // Poses (`base`, environment `pose`) are read by src/robot_yaml.cpp's parsePose.
  const std::string robot_yaml = slurp(kSource + "/src/robot_yaml.cpp");
  const size_t parse_pose = robot_yaml.find("Eigen::Isometry3d parsePose(");
  ASSERT_NE(parse_pose, std::string::npos) << "parsePose not found in src/robot_yaml.cpp";
  for (const auto& k : checkKeysLiterals(robot_yaml, parse_pose, true)) keys.insert(k);
  // Sanity: the parser found the lists (the root list alone has 13 keys).
  ASSERT_GE(keys.size(), 60u) << "found only " << keys.size() << " keys in the checkKeys lists: has the loader changed?";
  for (const char* k : {"robot", "duration", "sigma_threshold", "cartesian_buffer", "appear_at", "xyz", "rpy"})
    ASSERT_TRUE(keys.count(k)) << "the key parser missed '" << k << "'";
  for (const auto& k : keys) expectDocumented(k, "scenario key");
}

// The names of an enum's table (enum_names.hpp), by the type name the loader's source spells.
template <class Enum>
void addNames(std::map<std::string, std::vector<std::string>>& m, const std::string& type) {
  for (const auto& e : EnumNames<Enum>::table) m[type].push_back(e.name);
}

TEST(ScenarioDocs, EveryChoiceTheLoaderKnowsIsDocumented) {
  const std::string code = slurp(kSource + "/src/scenario.cpp");
  std::map<std::string, std::vector<std::string>> tables;
  addNames<TrajectoryBlend>(tables, "TrajectoryBlend");
  addNames<RiskShaping>(tables, "RiskShaping");
  addNames<RiskBias>(tables, "RiskBias");
  addNames<AvoidanceKind>(tables, "AvoidanceKind");
  addNames<BoundaryLayer>(tables, "BoundaryLayer");
  addNames<NominalTask::Kind>(tables, "NominalTask::Kind");
  addNames<OrientationMode>(tables, "OrientationMode");
  addNames<RecordingEnd>(tables, "RecordingEnd");
  addNames<HumanPrediction>(tables, "HumanPrediction");
  addNames<InferredPolicy>(tables, "InferredPolicy");
  addNames<PlantKind>(tables, "PlantKind");
  addNames<RecordingFormat>(tables, "RecordingFormat");
  addNames<Saturation>(tables, "Saturation");
  std::set<std::string> choices;
  // choice<Enum>(field): the enum's table; choice<Enum>(field, {{"name", Enum::Value}, ...}): the list; and
  // comparisons such as type == "sphere".
  static const std::regex by_table("choice<([A-Za-z:]+)>\\([^,()]+(\\([^()]*\\))?\\)");
  static const std::regex option("\\{\"([a-z_0-9]+)\",\\s*[A-Za-z:]+::");
  static const std::regex compare("== \"([a-z_]+)\"");
  int tabled = 0;
  for (std::sregex_iterator it(code.begin(), code.end(), by_table), end; it != end; ++it) {
    const std::string type = (*it)[1];
    ASSERT_TRUE(tables.count(type)) << "the loader reads enum " << type << " by its name table: add it to this test";
    for (const auto& n : tables[type]) choices.insert(n);
    ++tabled;
  }
  EXPECT_GE(tabled, 13) << "found only " << tabled << " choice<Enum>(field) calls: has the loader changed?";
  for (const std::regex* re : {&option, &compare})
    for (std::sregex_iterator it(code.begin(), code.end(), *re), end; it != end; ++it) choices.insert((*it)[1]);
  ASSERT_GE(choices.size(), 25u) << "found only " << choices.size() << " choices: has the loader changed?";
  for (const auto& c : choices) expectDocumented(c, "choice");
}

// ---- outputs of a real run --------------------------------------------------------------------------------

// Every key of a JSON document as a path: "a", "a.b" for nested objects, "a[].b" in the objects of a list.
class JsonKeys {
 public:
  explicit JsonKeys(const std::string& text) : s_(text) {
    value("");
    ws();
    if (i_ != s_.size()) bad_ = true;
  }
  const std::set<std::string>& keys() const { return keys_; }
  bool ok() const { return !bad_; }

 private:
  void ws() {
    while (i_ < s_.size() && std::isspace(static_cast<unsigned char>(s_[i_]))) ++i_;
  }
  std::string str() {
    std::string out;
    ++i_;  // opening quote
    while (i_ < s_.size() && s_[i_] != '"') {
      if (s_[i_] == '\\') ++i_;
      if (i_ < s_.size()) out += s_[i_++];
    }
    ++i_;  // closing quote
    return out;
  }
  void value(const std::string& path) {
    ws();
    if (i_ >= s_.size()) {
      bad_ = true;
      return;
    }
    if (s_[i_] == '{') {
      ++i_;
      ws();
      if (i_ < s_.size() && s_[i_] == '}') {
        ++i_;
        return;
      }
      while (i_ < s_.size() && !bad_) {
        ws();
        if (s_[i_] != '"') {
          bad_ = true;
          return;
        }
        const std::string key = str();
        const std::string child = path.empty() ? key : path + "." + key;
        keys_.insert(child);
        ws();
        if (i_ >= s_.size() || s_[i_] != ':') {
          bad_ = true;
          return;
        }
        ++i_;
        value(child);
        ws();
        if (i_ < s_.size() && s_[i_] == ',') {
          ++i_;
          continue;
        }
        if (i_ < s_.size() && s_[i_] == '}') {
          ++i_;
          return;
        }
        bad_ = true;
      }
      return;
    }
    if (s_[i_] == '[') {
      ++i_;
      ws();
      if (i_ < s_.size() && s_[i_] == ']') {
        ++i_;
        return;
      }
      while (i_ < s_.size() && !bad_) {
        value(path + "[]");
        ws();
        if (i_ < s_.size() && s_[i_] == ',') {
          ++i_;
          continue;
        }
        if (i_ < s_.size() && s_[i_] == ']') {
          ++i_;
          return;
        }
        bad_ = true;
      }
      return;
    }
    if (s_[i_] == '"') {
      str();
      return;
    }
    const size_t start = i_;
    while (i_ < s_.size() && s_[i_] != ',' && s_[i_] != '}' && s_[i_] != ']' && !std::isspace(static_cast<unsigned char>(s_[i_])))
      ++i_;
    if (i_ == start) bad_ = true;
  }

  const std::string s_;
  size_t i_ = 0;
  bool bad_ = false;
  std::set<std::string> keys_;
};

// A short run with one static and one moving body, recorded as `riskspace run` records it.
class RecordedRun : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    const std::string yaml = R"(name: docs_output_check
robot: ur5e
duration: 0.05
rates: {control: 4000, command: 200, sensing: 30, log: 200}
controller: {type: vic}
environment:
  - name: ball
    shape: {type: sphere, radius: 0.05}
    pose: {xyz: [0.6, 0.13, 0.49]}
  - name: arm
    shape: {type: capsule, a: [0, 0, 0], b: [0.2, 0, 0], radius: 0.04}
    motion: {type: path, waypoints: [[0.5, 0.4, 0.5], [0.5, 0.35, 0.5]], times: [0, 0.05]}
)";
    config_ = new riskspace::SimulationConfig(riskspace::loadScenarioString(yaml, "docs_output_check.yaml", ""));
    dir_ = new std::string((fs::temp_directory_path() / ("riskspace_scenario_docs_test_" + std::to_string(::getpid()))).string());
    {
      riskspace::RunWriter writer(*dir_, yaml);
      riskspace::simulate(*config_, &writer);
    }
  }
  static void TearDownTestSuite() {
    std::error_code ec;
    fs::remove_all(*dir_, ec);
    delete config_;
    delete dir_;
  }

  // The documented name of a column: per-dof and per-body columns as their patterns.
  static std::string pattern(const std::string& col) {
    for (const char* prefix : {"qdd_", "qd_", "q_"})
      for (const auto& dof : config_->model.dofNames())
        if (col == prefix + dof) return std::string(prefix) + "<joint>";
    for (const auto& b : config_->scene.bodies)
      if (col.size() > b.name.size() + 1 && col.compare(0, b.name.size() + 1, b.name + "_") == 0)
        return "<body>" + col.substr(b.name.size());
    return col;
  }

  static riskspace::SimulationConfig* config_;
  static std::string* dir_;
};

riskspace::SimulationConfig* RecordedRun::config_ = nullptr;
std::string* RecordedRun::dir_ = nullptr;

TEST_F(RecordedRun, EveryTimeSeriesColumnIsDocumented) {
  // The header as written (readRunFolder refuses a header that is not timeSeriesColumns of the run).
  const std::vector<std::string> cols = riskspace::readRunFolder(*dir_).series.columns();
  ASSERT_GE(cols.size(), 20u + 3u * 6u + 2u * 7u) << "timeseries.csv has too few columns";
  for (const auto& c : cols) expectDocumented(pattern(c), "timeseries.csv column '" + c + "', documented as");
}

TEST_F(RecordedRun, EveryPairsColumnIsDocumented) {
  // readRunFolder refuses a pairs.csv whose header is not these columns.
  ASSERT_TRUE(riskspace::readRunFolder(*dir_).pairs.has_value()) << "pairs.csv missing";
  const std::vector<std::string> cols = riskspace::pairsColumns();
  ASSERT_GE(cols.size(), 10u) << "pairs.csv too short";
  for (const auto& c : cols) expectDocumented(c, "pairs.csv column");
}

TEST_F(RecordedRun, EverySummaryKeyIsDocumented) {
  const JsonKeys keys(slurp(*dir_ + "/summary.json"));
  ASSERT_TRUE(keys.ok()) << "summary.json does not parse";
  ASSERT_GE(keys.keys().size(), 25u);
  for (const auto& k : keys.keys()) expectDocumented(k, "summary.json key");
}

TEST_F(RecordedRun, EveryRunJsonKeyIsDocumented) {
  const JsonKeys keys(slurp(*dir_ + "/run.json"));
  ASSERT_TRUE(keys.ok()) << "run.json does not parse";
  ASSERT_GE(keys.keys().size(), 15u);
  for (const auto& k : keys.keys()) expectDocumented(k, "run.json key");
}

TEST_F(RecordedRun, ScenarioYamlIsWritten) {
  EXPECT_TRUE(fs::exists(*dir_ + "/scenario.yaml"));
  expectDocumented("scenario.yaml", "run file");
}

// ---- riskspace sweep --------------------------------------------------------------------------------------

TEST(ScenarioDocs, EverySweepColumnIsDocumented) {
  const std::string code = slurp(kSource + "/apps/riskspace/run.cpp");
  ASSERT_FALSE(code.empty()) << "cannot read apps/riskspace/run.cpp (the sweep)";
  ASSERT_NE(code.find("csv << \"run\";"), std::string::npos) << "sweep.csv's first column is no longer `run`";
  // The columns are a table of {"name", [](const SimulationSummary& r) {...}} entries, then `error`.
  ASSERT_NE(code.find("csv << \",error\\n\";"), std::string::npos) << "sweep.csv's last column is no longer `error`";
  std::vector<std::string> cols{"run", "<key>", "error"};
  static const std::regex entry("\\{\"([a-z_0-9]+)\", \\[\\]\\(const SimulationSummary& r\\)");
  for (std::sregex_iterator it(code.begin(), code.end(), entry), e; it != e; ++it) cols.push_back((*it)[1]);
  const std::string header = "(the column table)";
  ASSERT_GE(cols.size(), 14u) << "sweep.csv header parsed as: " << header;
  for (const auto& col : cols) expectDocumented(col, "sweep.csv column");
}

}  // namespace
