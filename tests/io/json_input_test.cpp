// The piecewise reading of large JSON texts (src/io/json_input.hpp, a detail of the nuScenes readers):
// tested here on its own with pieces of a few bytes, so that every boundary case (a piece cut after each
// element, strings with escapes, brackets and commas inside strings, blocks with and without backslashes,
// the SSE2 path and the byte-by-byte tail) is met in texts small enough to check against a whole parse.
#include "../../src/io/json_input.hpp"

#include <random>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <gtest/gtest.h>

namespace mot3d::io::detail {
namespace {

/// Each element of the root array, as its raw JSON (minified by simdjson), read whole.
std::vector<std::string> elements_whole(const std::string& text) {
  JsonFile file(std::string_view(text), "whole.json");
  std::vector<std::string> out;
  for (auto element : file.document().get_array()) {
    out.emplace_back(std::string_view(simdjson::to_json_string(element)));
  }
  return out;
}

/// The same through array_pieces and parse_piece; `pieces` gets how many there were.
std::vector<std::string> elements_in_pieces(const std::string& text, std::size_t piece_bytes, std::size_t& pieces) {
  JsonFile file(std::string_view(text), "pieces.json", piece_bytes);
  const std::vector<JsonFile::Piece> cut = file.array_pieces();
  pieces = cut.size();
  std::vector<std::string> out;
  for (const JsonFile::Piece& p : cut) {
    EXPECT_TRUE(text[p.first] == '[' || text[p.first] == ',') << p.first;
    EXPECT_TRUE(text[p.last] == ']' || text[p.last] == ',') << p.last;
    for (auto element : file.parse_piece(p, '[', ']').get_array()) {
      out.emplace_back(std::string_view(simdjson::to_json_string(element)));
    }
    file.expect_end();
  }
  return out;
}

/// A random JSON string's body: letters, and now and then an escape, a quote, a bracket or a comma.
std::string random_string(std::mt19937& rng) {
  static const std::vector<std::string> parts = {"a", "b", "tok", "\\\"", "\\\\", "\\n", "\\u0041", "[",
                                                 "]", "{", "}",   ",",    ":",    " ",   "\\/",     "\\\\\\\""};
  std::string s;
  const int n = std::uniform_int_distribution<int>(0, 6)(rng);
  for (int i = 0; i < n; ++i) s += parts[std::uniform_int_distribution<std::size_t>(0, parts.size() - 1)(rng)];
  return s;
}

std::string random_value(std::mt19937& rng, int depth) {
  const int kind = std::uniform_int_distribution<int>(0, depth > 2 ? 3 : 5)(rng);
  const auto space = [&] { return std::string(std::uniform_int_distribution<int>(0, 2)(rng), " \n"[rng() % 2]); };
  switch (kind) {
    case 0:
      return fmt::format("{}", std::uniform_real_distribution<double>(-1e3, 1e3)(rng));
    case 1:
      return "\"" + random_string(rng) + "\"";
    case 2:
      return "true";
    case 3:
      return "null";
    case 4: {
      std::string a = "[" + space();
      const int n = std::uniform_int_distribution<int>(0, 3)(rng);
      for (int i = 0; i < n; ++i) a += (i ? "," + space() : "") + random_value(rng, depth + 1);
      return a + space() + "]";
    }
    default: {
      std::string o = "{" + space();
      const int n = std::uniform_int_distribution<int>(0, 4)(rng);
      for (int i = 0; i < n; ++i) {
        o += fmt::format("{}\"k{}{}\"{}:{}{}", i ? "," + space() : "", i, random_string(rng), space(), space(),
                         random_value(rng, depth + 1));
      }
      return o + space() + "}";
    }
  }
}

TEST(JsonPieces, ElementsInPiecesAreTheElementsReadWhole) {
  std::mt19937 rng(2026);
  for (int trial = 0; trial < 300; ++trial) {
    std::string text = "[";
    const int n = std::uniform_int_distribution<int>(1, 40)(rng);
    for (int i = 0; i < n; ++i) text += (i ? (rng() % 2 ? ",\n" : ",") : "") + random_value(rng, 0);
    text += rng() % 2 ? "]\n" : "]";
    const std::vector<std::string> whole = elements_whole(text);
    for (const std::size_t piece_bytes : {std::size_t{1}, std::size_t{7}, std::size_t{64}, std::size_t{300}}) {
      std::size_t pieces = 0;
      const std::vector<std::string> cut = elements_in_pieces(text, piece_bytes, pieces);
      if (text.size() > piece_bytes) {
        EXPECT_GE(pieces, 1U) << text;
        EXPECT_EQ(cut, whole) << text;
      } else {
        EXPECT_EQ(pieces, 0U) << "a text of one piece is read whole";
      }
    }
  }
}

TEST(JsonPieces, APieceHoldsAtLeastItsBytesOfWholeElements) {
  std::string text = "[";
  for (int i = 0; i < 1000; ++i)
    text += fmt::format("{}{{\"token\": \"t{}\", \"x\": [1, 2, {}]}}", i ? ", " : "", i, i);
  text += "]";
  JsonFile file(std::string_view(text), "t.json", 4096);
  const std::vector<JsonFile::Piece> pieces = file.array_pieces();
  ASSERT_GT(pieces.size(), 5U);
  EXPECT_EQ(pieces.front().first, 0U);
  EXPECT_EQ(pieces.back().last, text.size() - 1);
  for (std::size_t i = 0; i + 1 < pieces.size(); ++i) {
    EXPECT_EQ(pieces[i].last, pieces[i + 1].first);
    EXPECT_GE(pieces[i].last - pieces[i].first, 4096U);
    EXPECT_LT(pieces[i].last - pieces[i].first, 4096U + 64);  // cut at the first comma past its size
  }
}

TEST(JsonPieces, ATextThatIsNotOnePlainArrayIsLeftToTheWholeParse) {
  for (const std::string& text : {
           std::string(R"({"a": [1, 2, 3, 4, 5, 6, 7, 8]})"),            // not an array
           std::string(R"(x [1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12])"),  // something before it
           std::string(R"([1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12] 5)"),  // something after it
           std::string(R"([1, 2, 3, 4, 5, 6, 7, 8, 9, 10] [1, 2])"),     // two values
           std::string(R"([1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12)"),     // not closed
           std::string(R"([1, 2, "3, 4, 5, 6, 7, 8, 9, 10, 11, 12])"),   // a string not closed
           std::string(R"([1, 2, 3, 4, 5, 6, 7, 8]], 9, 10, 11, 12])"),  // closed twice
       }) {
    JsonFile file(std::string_view(text), "t.json", 4);
    EXPECT_TRUE(file.array_pieces().empty()) << text;
  }
}

TEST(JsonPieces, AnErrorInALaterPieceIsReportedAtItsLineAndColumn) {
  std::string text = "[\n";
  for (int i = 0; i < 50; ++i) text += fmt::format("{{\"k\": {}}},\n", i);
  text += "{\"k\": tru}\n]";  // line 52
  JsonFile file(std::string_view(text), "bad.json", 32);
  const std::vector<JsonFile::Piece> pieces = file.array_pieces();
  ASSERT_GT(pieces.size(), 3U);
  std::string error;
  try {
    for (const JsonFile::Piece& p : pieces) {
      for (auto element : file.parse_piece(p, '[', ']').get_array()) {
        std::int64_t k = 0;
        if (element["k"].get_int64().get(k) != simdjson::SUCCESS) file.fail("'k' is not an integer");
      }
    }
  } catch (const ParseError& e) {
    error = e.what();
  }
  EXPECT_NE(error.find("bad.json:52:"), std::string::npos) << error;
}

TEST(JsonPieces, AnObjectsMembersAndItsInnerObjectInPieces) {
  std::string results;
  for (int i = 0; i < 200; ++i) {
    results += fmt::format("{}\"s{}\": [{{\"v\": \"a,}}]{{\\\"\", \"n\": {}}}]", i ? ", " : "", i, i);
  }
  const std::string text = R"({"meta": {"use_lidar": true, "x": [1, {"y": 2}]}, "n": 5, "name": "a}b",)"
                           R"( "results": {)" +
                           results + "}}\n";
  JsonFile file(std::string_view(text), "s.json", 512);
  const JsonFile::ObjectOutline outline = file.object_outline("results");
  ASSERT_EQ(outline.members.size(), 4U);
  const auto value = [&](std::size_t i) {
    return text.substr(outline.members[i].value_first,
                       outline.members[i].value_last - outline.members[i].value_first + 1);
  };
  EXPECT_EQ(outline.members[0].key, "meta");
  EXPECT_EQ(value(0), R"({"use_lidar": true, "x": [1, {"y": 2}]})");
  EXPECT_EQ(outline.members[1].key, "n");
  EXPECT_EQ(value(1), "5");
  EXPECT_EQ(outline.members[2].key, "name");
  EXPECT_EQ(value(2), R"("a}b")");
  EXPECT_EQ(outline.members[3].key, "results");
  ASSERT_GT(outline.inner_pieces.size(), 3U);
  int samples = 0;
  for (const JsonFile::Piece& p : outline.inner_pieces) {
    simdjson::ondemand::object o = file.parse_piece(p, '{', '}').get_object();
    for (auto member : o) {
      EXPECT_EQ(std::string_view(member.unescaped_key()), fmt::format("s{}", samples));
      simdjson::ondemand::array boxes = member.value().get_array();
      for (auto box : boxes) {
        EXPECT_EQ(std::string_view(box["v"].get_string()), "a,}]{\"");
        EXPECT_EQ(std::int64_t(box["n"].get_int64()), samples);
      }
      ++samples;
    }
    file.expect_end();
  }
  EXPECT_EQ(samples, 200);
  // Left to the whole parse, which says what is wrong: a key given twice, a key with an escape, the inner
  // member missing or not an object, something after the object.
  for (const std::string& bad : {
           std::string(R"({"results": {"a": 1}, "results": {"b": 2}, "meta": {}})"),
           std::string(R"({"re\u0073ults": {"a": 1}, "meta": {"m": [1, 2, 3, 4, 5]}})"),
           std::string(R"({"meta": {"m": [1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12]}})"),
           std::string(R"({"results": [1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12], "meta": {}})"),
           std::string(R"({"results": {"a": [1, 2, 3, 4, 5, 6, 7, 8, 9]}, "meta": {}} x)"),
       }) {
    JsonFile f(std::string_view(bad), "t.json", 8);
    EXPECT_TRUE(f.object_outline("results").members.empty()) << bad;
  }
}

}  // namespace
}  // namespace mot3d::io::detail
