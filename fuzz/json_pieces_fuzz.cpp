// Fuzz target: the piecewise reading of large JSON arrays and objects (src/io/json_input.hpp), with an
// oracle. The first byte picks a piece size of 1-64 bytes, the rest is the text. When simdjson's DOM parser
// (which validates everything) accepts the text as an array, the elements read piece by piece must be the
// elements read whole; for an object, the members' values and the inner object's members likewise. Any
// other text must only be read without a crash (the readers fall back to the whole parse, or fail).

#include <cstdint>
#include <cstdlib>
#include <string>
#include <string_view>
#include <vector>

#include <simdjson.h>

#include "../src/io/json_input.hpp"

namespace {

using mot3d::io::detail::JsonFile;

std::string minified(simdjson::dom::element e) { return simdjson::minify(e); }

void check_array(std::string_view text, std::size_t piece_bytes, simdjson::dom::array whole) {
  JsonFile file(text, "fuzz.json", piece_bytes);
  const std::vector<JsonFile::Piece> pieces = file.array_pieces();
  if (pieces.empty()) return;
  std::vector<std::string> cut;
  for (const JsonFile::Piece& p : pieces) {
    simdjson::dom::parser dom;  // the piece as the document simdjson's strict parser sees
    simdjson::ondemand::array a;
    if (file.parse_piece(p, '[', ']').get_array().get(a) != simdjson::SUCCESS) std::abort();
    for (auto element : a) {
      std::string_view raw;
      if (simdjson::to_json_string(element).get(raw) != simdjson::SUCCESS) std::abort();
      simdjson::dom::element e;
      if (dom.parse(std::string(raw)).get(e) != simdjson::SUCCESS) std::abort();
      cut.push_back(minified(e));
    }
  }
  std::size_t i = 0;
  for (simdjson::dom::element e : whole) {
    if (i >= cut.size() || cut[i] != minified(e)) std::abort();
    ++i;
  }
  if (i != cut.size()) std::abort();
}

void check_object(std::string_view text, std::size_t piece_bytes, simdjson::dom::object whole) {
  for (const char* inner : {"results", "a", ""}) {
    JsonFile file(text, "fuzz.json", piece_bytes);
    const JsonFile::ObjectOutline outline = file.object_outline(inner);
    if (outline.members.empty()) continue;
    std::size_t i = 0;
    for (simdjson::dom::key_value_pair kv : whole) {
      if (i >= outline.members.size() || outline.members[i].key != kv.key) std::abort();
      const auto& m = outline.members[i];
      simdjson::dom::parser dom;
      simdjson::dom::element value;
      if (dom.parse(std::string(text.substr(m.value_first, m.value_last - m.value_first + 1))).get(value) !=
          simdjson::SUCCESS) {
        std::abort();
      }
      if (minified(value) != minified(kv.value)) std::abort();
      if (kv.key == inner) {
        std::vector<std::string> members;
        for (const JsonFile::Piece& p : outline.inner_pieces) {
          simdjson::ondemand::object o;
          if (file.parse_piece(p, '{', '}').get_object().get(o) != simdjson::SUCCESS) std::abort();
          for (auto field : o) {
            std::string_view raw;
            if (simdjson::to_json_string(field.value()).get(raw) != simdjson::SUCCESS) std::abort();
            simdjson::dom::element e;
            if (dom.parse(std::string(raw)).get(e) != simdjson::SUCCESS) std::abort();
            members.push_back(minified(e));
          }
        }
        std::size_t j = 0;
        for (simdjson::dom::key_value_pair inner_kv : simdjson::dom::object(kv.value)) {
          if (j >= members.size() || members[j] != minified(inner_kv.value)) std::abort();
          ++j;
        }
        if (j != members.size()) std::abort();
      }
      ++i;
    }
    if (i != outline.members.size()) std::abort();
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  const std::size_t piece_bytes = 1 + data[0] % 64;
  const std::string_view text(reinterpret_cast<const char*>(data) + 1, size - 1);
  simdjson::dom::parser dom;
  simdjson::dom::element root;
  try {
    if (dom.parse(std::string(text)).get(root) == simdjson::SUCCESS) {
      simdjson::dom::array a;
      simdjson::dom::object o;
      if (root.get_array().get(a) == simdjson::SUCCESS) check_array(text, piece_bytes, a);
      if (root.get_object().get(o) == simdjson::SUCCESS) check_object(text, piece_bytes, o);
      return 0;
    }
    // Not valid JSON: the outlines may cut it anyhow, and reading the pieces may fail, but not crash.
    JsonFile file(text, "fuzz.json", piece_bytes);
    for (const JsonFile::Piece& p : file.array_pieces()) {
      simdjson::ondemand::array a;
      if (file.parse_piece(p, '[', ']').get_array().get(a) != simdjson::SUCCESS) break;
      for (auto element : a) {
        std::string_view raw;
        if (simdjson::to_json_string(element).get(raw) != simdjson::SUCCESS) break;
      }
    }
    (void)file.object_outline("results");
  } catch (const mot3d::io::ParseError&) {
  } catch (const simdjson::simdjson_error&) {
  }
  return 0;
}
