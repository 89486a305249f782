// Human recordings: which format a file is (extension and content), and the entry points readRecording and
// readRecordingText, which check the options and hand the lines to the format's reader.
#include "riskspace/human_recording.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "human_recording_internal.hpp"
#include "riskspace/errors.hpp"
#include "riskspace/format.hpp"

namespace riskspace {
namespace {

using detail::isBlank;
using detail::kKinectValues;
using detail::lower;
using detail::splitCommas;
using detail::splitLines;
using detail::splitWhitespace;
using detail::TextLine;
using detail::trim;

RecordingFormat detectFormat(const std::vector<TextLine>& lines, const std::string& source) {
  const std::string ext = lower(std::filesystem::path(source).extension().string());
  if (ext == ".bvh") return RecordingFormat::Bvh;
  // The vendors' CSVs by their first column (after any comments), the JSON formats by their keys.
  bool comment = false;
  for (const TextLine& line : lines) {
    if (isBlank(line.text)) continue;
    const std::string_view t = trim(line.text);
    if (t.front() == '#') {
      comment = true;
      continue;
    }
    const std::string_view first = splitCommas(t)[0];
    if (first == "timestamp_usec") return RecordingFormat::AzureKinectCsv;
    if (first == "timestamp_ns") return RecordingFormat::ZedCsv;
    if (!comment && t.front() == '{') {
      if (t.find("\"world_landmarks\"") != std::string_view::npos) return RecordingFormat::MediaPipeJsonl;
      for (const TextLine& l : lines)
        if (l.text.find("\"people\"") != std::string_view::npos) return RecordingFormat::OpenPoseJson;
      throw InputError(source, line.number, "format", std::string(t.substr(0, 40)),
                       "a JSON recording, but neither MediaPipe (world_landmarks) nor OpenPose (people); name the format");
    }
    break;
  }
  for (const TextLine& line : lines) {
    if (isBlank(line.text)) continue;
    const std::string_view t = trim(line.text);
    if (t.front() == '#') return RecordingFormat::RiskspaceCsv;  // of the other formats, only the plain one has comments
    if (splitWhitespace(t)[0] == "HIERARCHY") return RecordingFormat::Bvh;
    if (t.find(',') != std::string_view::npos) {
      const std::vector<std::string_view> f = splitCommas(t);
      if (f[0] == "t" || std::isalpha(static_cast<unsigned char>(f[0].empty() ? '0' : f[0].front())))
        return RecordingFormat::RiskspaceCsv;
      if (f.size() == static_cast<size_t>(kKinectValues) ||
          (f.size() == static_cast<size_t>(kKinectValues) + 1 && f.back().empty()))
        return RecordingFormat::Kinect2Csv;
    } else if (splitWhitespace(t).size() == 18) {
      return RecordingFormat::OpenPose3d;
    }
    throw InputError(source, line.number, "format", std::string(t.substr(0, 40)),
                     "cannot tell the recording format: expected a BVH file (HIERARCHY), a Kinect v2 CSV (101 "
                     "comma-separated values a line), an OpenPose 3D text file (18 columns), a riskspace CSV "
                     "(a header 't,<joint>_x,...'), an Azure Kinect or ZED CSV (a header 'timestamp_usec,...' or "
                     "'timestamp_ns,...'), MediaPipe or OpenPose JSON; name the format");
  }
  throw InputError(source, 0, "file", "", "the file is empty");
}

}  // namespace

const char* recordingFormatName(RecordingFormat format) { return enumName(format); }

HumanRecording readRecordingText(const std::string& text, const std::string& source, const RecordingOptions& options) {
  const std::vector<TextLine> lines = splitLines(text);
  bool blank = true;
  for (const TextLine& l : lines) blank = blank && isBlank(l.text);
  if (blank) throw InputError(source, 0, "file", "", "the file is empty");
  if (options.length_scale < 0.0 || !std::isfinite(options.length_scale))
    throw InputError(source, 0, "length_scale", formatNumber(options.length_scale),
                     "expected metres per file unit (> 0), or 0 for the format's default");
  if (options.frame_rate_hz < 0.0 || !std::isfinite(options.frame_rate_hz))
    throw InputError(source, 0, "frame_rate_hz", formatNumber(options.frame_rate_hz),
                     "expected a frame rate in Hz (> 0), or 0 when the file has timestamps");
  const RecordingFormat format =
      options.format == RecordingFormat::Auto ? detectFormat(lines, source) : options.format;
  HumanRecording rec;
  rec.source = source;
  rec.format = recordingFormatName(format);
  switch (format) {
    case RecordingFormat::Kinect2Csv: return detail::readKinect(lines, std::move(rec));
    case RecordingFormat::Bvh: return detail::readBvh(lines, std::move(rec), options.length_scale);
    case RecordingFormat::OpenPose3d: return detail::readOpenPose(lines, std::move(rec), options.frame_rate_hz);
    case RecordingFormat::RiskspaceCsv: return detail::readRiskspaceCsv(lines, std::move(rec));
    case RecordingFormat::AzureKinectCsv: return detail::readAzureKinect(lines, std::move(rec), options);
    case RecordingFormat::ZedCsv: return detail::readZed(lines, std::move(rec), options);
    case RecordingFormat::MediaPipeJsonl: return detail::readMediaPipe(lines, std::move(rec), options);
    case RecordingFormat::OpenPoseJson: return detail::readOpenPoseJson({{source, text}}, std::move(rec), options);
    default: break;
  }
  throw InputError(source, 0, "format", "", "unknown recording format");
}

HumanRecording readRecording(const std::string& path, const RecordingOptions& options) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) {
    // OpenPose's --write_json folder: one frame per file, in name order.
    if (options.format != RecordingFormat::Auto && options.format != RecordingFormat::OpenPoseJson)
      throw InputError(path, 0, "format", recordingFormatName(options.format), "a folder is read as OpenPose JSON (one frame per file)");
    // With several cameras (--3d), OpenPose writes per frame `<name>_keypoints.json` for the first view and
    // `<name>_keypoints_<i>.json` for view i, each with the same pose_keypoints_3d: only the first is a frame.
    std::vector<std::string> files;
    long other_views = 0;
    for (const auto& e : std::filesystem::directory_iterator(path)) {
      if (!e.is_regular_file() || lower(e.path().extension().string()) != ".json") continue;
      const std::string stem = e.path().stem().string();
      const size_t tag = stem.rfind("_keypoints_");
      if (tag != std::string::npos && tag + 11 < stem.size() &&
          std::all_of(stem.begin() + static_cast<long>(tag + 11), stem.end(), [](char c) { return c >= '0' && c <= '9'; })) {
        ++other_views;
        continue;
      }
      files.push_back(e.path().string());
    }
    std::sort(files.begin(), files.end());
    if (files.empty()) throw InputError(path, 0, "file", "", "the folder has no .json files (OpenPose JSON: one frame per file)");
    if (options.frame_rate_hz < 0.0 || !std::isfinite(options.frame_rate_hz))
      throw InputError(path, 0, "frame_rate_hz", formatNumber(options.frame_rate_hz), "expected a frame rate in Hz (> 0)");
    if (options.length_scale < 0.0 || !std::isfinite(options.length_scale))
      throw InputError(path, 0, "length_scale", formatNumber(options.length_scale),
                       "expected metres per file unit (> 0), or 0 for the format's default");
    std::vector<detail::JsonDocument> docs;
    for (const std::string& f : files) {
      docs.push_back({f, readInputFile(f, "file", kMaxRecordingBytes)});
    }
    HumanRecording rec;
    rec.source = path;
    rec.format = recordingFormatName(RecordingFormat::OpenPoseJson);
    HumanRecording r = detail::readOpenPoseJson(docs, std::move(rec), options);
    if (other_views > 0)
      r.report.notes.push_back(std::to_string(other_views) +
                               " files *_keypoints_<view>.json skipped: OpenPose's other camera views, the same 3D keypoints as "
                               "each frame's *_keypoints.json");
    return r;
  }
  return readRecordingText(readInputFile(path, "file", kMaxRecordingBytes), path, options);
}

}  // namespace riskspace
