// The MCAP writer byte by byte against the format's record layouts (read here by a small parser written
// from the specification), and `riskspace export` of a run folder: a message per row on every topic, the
// values the run folder's. tests/mcap/mcap_reader_test.mjs reads the same kind of file with @mcap/core.
#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "cli_support.hpp"
#include "riskspace/errors.hpp"
#include "riskspace/mcap.hpp"
#include "riskspace/run_export.hpp"
#include "riskspace/run_folder.hpp"

namespace riskspace {
namespace {

namespace fs = std::filesystem;
using test::slurp;
using test::TempDir;

std::uint64_t le(const std::string& b, size_t at, int bytes) {
  std::uint64_t v = 0;
  for (int i = bytes - 1; i >= 0; --i) v = (v << 8) | static_cast<unsigned char>(b.at(at + static_cast<size_t>(i)));
  return v;
}
std::string lestr(const std::string& b, size_t& at) {
  const size_t n = le(b, at, 4);
  std::string s = b.substr(at + 4, n);
  at += 4 + n;
  return s;
}

struct Record {
  std::uint8_t op;
  size_t at;       // offset of the opcode
  std::string body;
};
// The records of [from, to): opcode, uint64 length, content.
std::vector<Record> records(const std::string& b, size_t from, size_t to) {
  std::vector<Record> out;
  for (size_t at = from; at < to;) {
    const auto op = static_cast<std::uint8_t>(b.at(at));
    const size_t len = le(b, at + 1, 8);
    out.push_back({op, at, b.substr(at + 9, len)});
    at += 9 + len;
  }
  return out;
}

TEST(Crc32, IsTheIeeeChecksumAndChains) {
  EXPECT_EQ(crc32("123456789"), 0xCBF43926u);  // the CRC-32 check value
  EXPECT_EQ(crc32(""), 0u);
  EXPECT_EQ(crc32("56789", crc32("1234")), crc32("123456789"));
}

TEST(McapWriter, WritesTheSpecificationsRecordsAndIndexes) {
  TempDir dir;
  const std::string path = dir.str("t.mcap");
  {
    McapWriter w(path);
    w.setChunkSize(200);  // several chunks
    const auto s = w.addSchema("foxglove.FrameTransforms", "jsonschema", "{}");
    EXPECT_EQ(s, 1);
    const auto a = w.addChannel(s, "/a", "json", {{"k", "v"}}), b = w.addChannel(s, "/b", "json");
    EXPECT_EQ(a, 0);
    EXPECT_EQ(b, 1);
    for (int i = 0; i < 20; ++i) w.write(i % 3 == 0 ? b : a, 1000u * static_cast<unsigned>(i), 7, "{\"i\":" + std::to_string(i) + "}");
    w.close();
    EXPECT_EQ(w.messageCount(), 20u);
    EXPECT_GT(w.chunkCount(), 2u);
    EXPECT_EQ(w.channelMessageCounts().at(b), 7u);
  }
  const std::string f = slurp(path);
  ASSERT_GT(f.size(), 16u + 29u);
  EXPECT_EQ(f.substr(0, 8), std::string("\x89MCAP0\r\n", 8));
  EXPECT_EQ(f.substr(f.size() - 8), std::string("\x89MCAP0\r\n", 8));
  // The footer: opcode 2, length 20, summary start, summary offset start, summary CRC.
  const size_t footer = f.size() - 8 - 29;
  ASSERT_EQ(f[footer], 0x02);
  EXPECT_EQ(le(f, footer + 1, 8), 20u);
  const size_t summary_start = le(f, footer + 9, 8), offsets_start = le(f, footer + 17, 8);
  EXPECT_EQ(le(f, footer + 25, 4), crc32(std::string_view(f).substr(summary_start, footer + 25 - summary_start)));

  // The data section: header, schema, channels, chunks each followed by its message indexes, data end.
  const auto data = records(f, 8, summary_start);
  ASSERT_GE(data.size(), 5u);
  EXPECT_EQ(data[0].op, mcap::kHeader);
  {
    size_t at = 0;
    EXPECT_EQ(lestr(data[0].body, at), "");
    EXPECT_EQ(lestr(data[0].body, at), "riskspace");
  }
  EXPECT_EQ(data[1].op, mcap::kSchema);
  EXPECT_EQ(data[2].op, mcap::kChannel);
  {
    size_t at = 4;  // id, schema id
    EXPECT_EQ(le(data[2].body, 2, 2), 1u);
    EXPECT_EQ(lestr(data[2].body, at), "/a");
    EXPECT_EQ(lestr(data[2].body, at), "json");
    EXPECT_EQ(le(data[2].body, at, 4), 4u + 1 + 4 + 1);  // the metadata map's byte length: "k" -> "v"
  }
  const Record& end = data.back();
  ASSERT_EQ(end.op, mcap::kDataEnd);
  EXPECT_EQ(le(end.body, 0, 4), crc32(std::string_view(f).substr(0, end.at)));

  // Every chunk: its CRC, its messages, and the message indexes after it pointing at them.
  std::map<size_t, std::string> chunks;  // offset -> records
  long messages = 0;
  for (size_t i = 0; i < data.size(); ++i) {
    if (data[i].op != mcap::kChunk) continue;
    const std::string& c = data[i].body;
    const std::uint64_t t0 = le(c, 0, 8), t1 = le(c, 8, 8), size = le(c, 16, 8);
    const std::uint32_t crc = static_cast<std::uint32_t>(le(c, 24, 4));
    size_t at = 28;
    EXPECT_EQ(lestr(c, at), "");  // no compression
    const size_t n = le(c, at, 8);
    const std::string recs = c.substr(at + 8, n);
    EXPECT_EQ(n, size);
    EXPECT_EQ(crc, crc32(recs));
    chunks[data[i].at] = recs;
    for (const Record& m : records(recs, 0, recs.size())) {
      ASSERT_EQ(m.op, mcap::kMessage);
      const std::uint64_t t = le(m.body, 6, 8);
      EXPECT_GE(t, t0);
      EXPECT_LE(t, t1);
      EXPECT_EQ(le(m.body, 14, 8), 7u);  // publish time
      ++messages;
    }
    for (size_t j = i + 1; j < data.size() && data[j].op == mcap::kMessageIndex; ++j) {
      const std::string& mi = data[j].body;
      const size_t entries = le(mi, 2, 4) / 16;
      for (size_t e = 0; e < entries; ++e) {
        const size_t off = le(mi, 6 + 16 * e + 8, 8);
        ASSERT_LT(off, recs.size());
        EXPECT_EQ(static_cast<std::uint8_t>(recs[off]), mcap::kMessage);
        EXPECT_EQ(le(recs, off + 9, 2), le(mi, 0, 2)) << "a message index entry points at another channel's message";
        EXPECT_EQ(le(recs, off + 9 + 6, 8), le(mi, 6 + 16 * e, 8)) << "its log time";
      }
    }
  }
  EXPECT_EQ(messages, 20);

  // The summary: schema, channels, statistics, chunk indexes; the summary offsets point at each group.
  const auto summary = records(f, summary_start, offsets_start);
  std::map<std::uint8_t, int> count;
  for (const Record& r : summary) ++count[r.op];
  EXPECT_EQ(count[mcap::kSchema], 1);
  EXPECT_EQ(count[mcap::kChannel], 2);
  EXPECT_EQ(count[mcap::kStatistics], 1);
  EXPECT_EQ(count[mcap::kChunkIndex], static_cast<int>(chunks.size()));
  for (const Record& r : summary) {
    if (r.op == mcap::kStatistics) {
      EXPECT_EQ(le(r.body, 0, 8), 20u);      // messages
      EXPECT_EQ(le(r.body, 8, 2), 1u);       // schemas
      EXPECT_EQ(le(r.body, 10, 4), 2u);      // channels
      EXPECT_EQ(le(r.body, 22, 4), chunks.size());
      EXPECT_EQ(le(r.body, 26, 8), 0u);      // first log time
      EXPECT_EQ(le(r.body, 34, 8), 19000u);  // last
    }
    if (r.op == mcap::kChunkIndex) {
      const size_t off = le(r.body, 16, 8), len = le(r.body, 24, 8);
      ASSERT_TRUE(chunks.count(off)) << "a chunk index points at no chunk";
      EXPECT_EQ(static_cast<std::uint8_t>(f[off]), mcap::kChunk);
      EXPECT_EQ(len, 9 + le(f, off + 1, 8));
      const size_t map_len = le(r.body, 32, 4);
      for (size_t e = 0; e < map_len / 10; ++e)
        EXPECT_EQ(static_cast<std::uint8_t>(f[le(r.body, 36 + 10 * e + 2, 8)]), mcap::kMessageIndex);
    }
  }
  for (const Record& r : records(f, offsets_start, footer)) {
    ASSERT_EQ(r.op, mcap::kSummaryOffset);
    const std::uint8_t group = static_cast<std::uint8_t>(r.body[0]);
    const size_t start = le(r.body, 1, 8);
    EXPECT_EQ(static_cast<std::uint8_t>(f[start]), group) << "a summary offset points at another group";
  }
}

TEST(McapWriter, AnUnwritablePathIsAnInputErrorNamingIt) {
  try {
    McapWriter w("/nonexistent-dir/x.mcap");
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent-dir/x.mcap"), std::string::npos) << e.what();
  }
}

TEST(RunExport, EveryNumericColumnButTheBodiesIsInExactlyOneSeriesGroup) {
  for (const std::string& c : timeSeriesColumns({"j1", "j2"}, {"ball"})) {
    const std::string g = seriesGroupOf(c);
    const bool body = c.rfind("ball_", 0) == 0;
    if (c == "t" || body) EXPECT_EQ(g, "") << c;
    else EXPECT_NE(g, "") << c << " is in no series topic";
  }
}

TEST(RunExport, TheDemoGivesOneMessagePerRowOnEveryTopic) {
  TempDir dir;
  const auto r = test::run("run " + std::string(RISKSPACE_SOURCE_DIR) + "/scenarios/demo.yaml --set duration=2 -q -o " + dir.str("run"));
  ASSERT_EQ(r.status, 0) << r.out;
  const RunFolder folder = readRunFolder(dir.str("run"));
  const McapExportResult x = exportRunToMcap(dir.str("run"), dir.str("demo.mcap"));
  const size_t n = folder.series.rows();
  EXPECT_EQ(x.rows, n);
  // The scene at 50 Hz of the 200 Hz log: rows 0, 4, 8, ... and the last.
  EXPECT_EQ(x.scene_stride, 4u);
  EXPECT_EQ(x.scene_rows, (n - 1) / 4 + 1 + ((n - 1) % 4 ? 1 : 0));
  for (const char* topic : {"/robot/bodies", "/people/bodies", "/tf", "/risk/pairs"}) {
    ASSERT_TRUE(x.per_topic.count(topic)) << topic;
    EXPECT_EQ(x.per_topic.at(topic), x.scene_rows) << topic;
  }
  for (const char* topic : {"/series/distance", "/series/risk", "/series/singular_values", "/series/tracking", "/series/ssm", "/series/joints"}) {
    ASSERT_TRUE(x.per_topic.count(topic)) << topic;
    EXPECT_EQ(x.per_topic.at(topic), n) << topic;
  }
  McapExportOptions every;
  every.scene_rate_hz = 0;
  EXPECT_EQ(exportRunToMcap(dir.str("run"), dir.str("every.mcap"), every).per_topic.at("/robot/bodies"), n);
  McapExportOptions bad;
  bad.scene_rate_hz = -1;
  EXPECT_THROW(exportRunToMcap(dir.str("run"), dir.str("bad.mcap"), bad), InputError);
  EXPECT_EQ(x.per_topic.at("/summary"), 1u);
  EXPECT_EQ(x.schema_of.at("/robot/bodies"), "foxglove.SceneUpdate");
  EXPECT_EQ(x.schema_of.at("/tf"), "foxglove.FrameTransforms");
  EXPECT_EQ(x.bytes, fs::file_size(dir.str("demo.mcap")));
  // The CLI says the same.
  const auto c = test::run("export " + dir.str("run") + " --mcap " + dir.str("cli.mcap"));
  ASSERT_EQ(c.status, 0) << c.out;
  EXPECT_NE(c.out.find(std::to_string(x.messages) + " messages"), std::string::npos) << c.out;
  EXPECT_EQ(slurp(dir.str("cli.mcap")), slurp(dir.str("demo.mcap"))) << "the export is deterministic";
}

TEST(RunExport, AMissingRunFolderIsAnInputError) {
  TempDir dir;
  EXPECT_THROW(exportRunToMcap(dir.str("nothing"), dir.str("x.mcap")), InputError);
  const auto c = test::run("export " + dir.str("nothing") + " --mcap " + dir.str("x.mcap"));
  EXPECT_EQ(c.status, 2) << c.out;
}

}  // namespace
}  // namespace riskspace
