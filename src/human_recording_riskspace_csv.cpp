// Human recordings: riskspace's plain CSV (a header `t,<joint>_x,<joint>_y,<joint>_z[,<joint>_state]...`,
// `#` comments, an optional `# nominal_rate_hz:` line) into the canonical skeleton. docs/human-formats.md
// describes the format; human_recording_writer.cpp writes it.
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <string>
#include <string_view>
#include <vector>

#include "human_recording_internal.hpp"
#include "riskspace/errors.hpp"
#include "riskspace/format.hpp"
#include "yaml_util.hpp"

namespace riskspace::detail {

using Eigen::Vector3d;

namespace {

std::vector<std::string> riskspaceColumnNames() {
  std::vector<std::string> names{"t"};
  for (int j = 0; j < kHumanJoints; ++j)
    for (const char* suffix : {"_x", "_y", "_z", "_state"}) names.push_back(std::string(jointName(j)) + suffix);
  return names;
}

bool isComment(std::string_view line) {
  const std::string_view t = trim(line);
  return !t.empty() && t.front() == '#';
}

}  // namespace

HumanRecording readRiskspaceCsv(const std::vector<TextLine>& lines, HumanRecording rec) {
  size_t i = 0;
  double stated_rate = 0.0;
  auto comment = [&](const TextLine& line) {  // "# nominal_rate_hz: 30"
    std::string_view t = trim(trim(line.text).substr(1));
    constexpr std::string_view key = "nominal_rate_hz";
    if (t.substr(0, key.size()) != key) return;
    t = trim(t.substr(key.size()));
    if (t.empty() || (t.front() != ':' && t.front() != '=')) return;
    t = trim(t.substr(1));
    if (!parseNumber(t, &stated_rate) || !(stated_rate > 0.0) || !std::isfinite(stated_rate))
      throw InputError(rec.source, line.number, "nominal_rate_hz", std::string(t), "expected a positive number (Hz)");
  };
  while (i < lines.size() && (isBlank(lines[i].text) || isComment(lines[i].text))) {
    if (isComment(lines[i].text)) comment(lines[i]);
    ++i;
  }
  if (i == lines.size()) throw InputError(rec.source, 0, "header", "", "the file has no header line");
  const TextLine& header = lines[i++];
  const std::vector<std::string_view> names = splitCommas(header.text);
  const std::vector<std::string> valid = riskspaceColumnNames();
  // Per column: -1 the time, else 4 * joint + (0, 1, 2 coordinate; 3 state).
  std::vector<int> role(names.size(), -2);
  std::array<std::array<int, 4>, kHumanJoints> col{};  // column of each joint's x, y, z, state; -1 none
  for (auto& c : col) c.fill(-1);
  int t_col = -1;
  for (size_t k = 0; k < names.size(); ++k) {
    const std::string name(names[k]);
    const auto it = std::find(valid.begin(), valid.end(), name);
    if (it == valid.end()) {
      const std::string l = lower(name);
      const std::string suggestion = l == "time" || l == "timestamp" || l == "time_s" || l == "t_s"
                                         ? std::string("t")
                                         : detail::closestMatch(name, valid);
      std::string problem = "unknown column";
      if (!suggestion.empty()) problem += "; did you mean '" + suggestion + "'?";
      else
        problem += "; the columns are t and <joint>_x, <joint>_y, <joint>_z, <joint>_state for the joints head, "
                   "neck, spine_shoulder, spine_mid, pelvis, shoulder|elbow|wrist|hand_left|right, "
                   "hip|knee|ankle|foot_left|right";
      throw InputError(rec.source, header.number, column(k, ""), name, problem);
    }
    const int v = static_cast<int>(it - valid.begin());
    const int prev = v == 0 ? t_col : col[static_cast<size_t>((v - 1) / 4)][static_cast<size_t>((v - 1) % 4)];
    if (prev >= 0)
      throw InputError(rec.source, header.number, column(k, ""), name,
                       "duplicate column (also column " + std::to_string(prev + 1) + ")");
    if (v == 0) t_col = static_cast<int>(k);
    else col[static_cast<size_t>((v - 1) / 4)][static_cast<size_t>((v - 1) % 4)] = static_cast<int>(k);
    role[k] = v - 1;
  }
  if (t_col < 0) throw InputError(rec.source, header.number, "header", std::string(trim(header.text)),
                                  "no time column 't'");
  for (int j = 0; j < kHumanJoints; ++j) {
    const auto& c = col[static_cast<size_t>(j)];
    const int n = (c[0] >= 0) + (c[1] >= 0) + (c[2] >= 0);
    if (n == 0 && c[3] < 0) continue;
    if (n < 3) {
      std::string missing;
      for (int a = 0; a < 3; ++a)
        if (c[static_cast<size_t>(a)] < 0) missing += (missing.empty() ? "" : ", ") + std::string(jointName(j)) + "_" + "xyz"[a];
      throw InputError(rec.source, header.number, "header", jointName(j),
                       "joint " + std::string(jointName(j)) + " lacks the column(s) " + missing);
    }
    rec.has[static_cast<size_t>(j)] = true;
  }
  std::vector<RawFrame> raw;
  for (; i < lines.size(); ++i) {
    const TextLine& line = lines[i];
    if (isBlank(line.text)) continue;
    if (isComment(line.text)) {
      comment(line);
      continue;
    }
    const std::vector<std::string_view> f = splitCommas(line.text);
    if (f.size() < names.size())
      throw InputError(rec.source, line.number, column(f.size(), std::string(names[f.size()])), "",
                       "the line ends after " + std::to_string(f.size()) + " of " + std::to_string(names.size()) +
                           " values (the header's columns): truncated?");
    if (f.size() > names.size())
      throw InputError(rec.source, line.number, column(names.size(), ""), std::string(f[names.size()]),
                       "the line has " + std::to_string(f.size()) + " values, the header " +
                           std::to_string(names.size()) + " columns");
    RawFrame r;
    r.line = line.number;
    const size_t tc = static_cast<size_t>(t_col);
    if (!parseNumber(f[tc], &r.t) || !std::isfinite(r.t))
      throw InputError(rec.source, line.number, column(tc, "t"), std::string(f[tc]),
                       "expected the frame time in seconds (a finite number)");
    for (int j = 0; j < kHumanJoints; ++j) {
      if (!rec.has[static_cast<size_t>(j)]) continue;
      const auto& c = col[static_cast<size_t>(j)];
      Vector3d p;
      bool empty = false;
      for (int a = 0; a < 3; ++a) {
        const size_t k = static_cast<size_t>(c[static_cast<size_t>(a)]);
        if (f[k].empty()) {
          empty = true;
          p[a] = std::numeric_limits<double>::quiet_NaN();
        } else if (!parseNumber(f[k], &p[a])) {
          throw InputError(rec.source, line.number, column(k, std::string(names[k])), std::string(f[k]),
                           "not a number (positions in metres; empty or nan for a missing joint)");
        }
      }
      JointState s = JointState::Tracked;
      if (c[3] >= 0) {
        const size_t k = static_cast<size_t>(c[3]);
        const std::string v = lower(f[k]);
        if (v == "tracked" || v == "2" || v.empty()) s = JointState::Tracked;
        else if (v == "inferred" || v == "1") s = JointState::Inferred;
        else if (v == "missing" || v == "0") s = JointState::Missing;
        else
          throw InputError(rec.source, line.number, column(k, std::string(names[k])), std::string(f[k]),
                           "expected tracked, inferred or missing (or 2, 1, 0)");
      }
      if (empty) {  // an empty cell: the file says the joint is not there
        bool any_nan = false;
        for (int a = 0; a < 3; ++a) any_nan |= !f[static_cast<size_t>(c[static_cast<size_t>(a)])].empty() && !std::isfinite(p[a]);
        if (any_nan) r.set(j, p, s);  // counted as NaN
        else {
          r.frame.position[static_cast<size_t>(j)] = p;
          r.frame.state[static_cast<size_t>(j)] = JointState::Missing;
          ++r.untracked;
        }
      } else {
        r.set(j, p, s);
      }
    }
    raw.push_back(std::move(r));
  }
  if (raw.empty()) throw InputError(rec.source, header.number, "file", "", "the file has a header but no frames");
  if (stated_rate > 0.0) {
    rec.nominal_rate_hz = stated_rate;
  } else if (raw.size() >= 2) {  // the median frame interval of the frames in order
    std::vector<double> dts;
    for (size_t k = 1; k < raw.size(); ++k)
      if (raw[k].t > raw[k - 1].t) dts.push_back(raw[k].t - raw[k - 1].t);
    if (!dts.empty()) {
      std::nth_element(dts.begin(), dts.begin() + static_cast<long>(dts.size() / 2), dts.end());
      rec.nominal_rate_hz = 1.0 / dts[dts.size() / 2];
      rec.report.notes.push_back("no '# nominal_rate_hz:' line: nominal rate " + formatFixed(rec.nominal_rate_hz, 3) +
                                 " Hz from the median frame interval");
    }
  }
  const double t0 = raw.front().t;
  if (t0 != 0.0) rec.report.notes.push_back("times shifted by " + formatNumber(-t0) + " s so that the first frame is at 0");
  finish(rec, raw, false);
  return rec;
}

}  // namespace riskspace::detail
