#include "json_input.hpp"

#include <algorithm>
#include <bit>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <limits>
#include <utility>
#include <vector>

#include <fcntl.h>
#if defined(__SSE2__)
#include <emmintrin.h>
#endif
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <fmt/format.h>

namespace mot3d::io::detail {

namespace {

/// Maps `size` bytes of `fd` followed by at least simdjson's padding of zeros: an anonymous zeroed region
/// reserved first, the file mapped privately over its start. Null when the system refuses (the caller
/// reads instead). `populate`: the page cache's pages mapped in one call, not one fault each (for a text
/// read whole).
void* map_padded(int fd, std::size_t size, bool populate, std::size_t& mapped) {
  const auto page = static_cast<std::size_t>(sysconf(_SC_PAGESIZE));
  mapped = (size + simdjson::SIMDJSON_PADDING + page - 1) / page * page;
  void* base = mmap(nullptr, mapped, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
  if (base == MAP_FAILED) return nullptr;
  const int flags = MAP_PRIVATE | MAP_FIXED | (populate ? MAP_POPULATE : 0);
  if (mmap(base, size, PROT_READ | PROT_WRITE, flags, fd, 0) == MAP_FAILED) {
    munmap(base, mapped);
    return nullptr;
  }
  return base;
}

bool is_space(char c) noexcept { return c == ' ' || c == '\n' || c == '\r' || c == '\t'; }

bool all_space(const char* p, std::size_t n) noexcept { return std::all_of(p, p + n, is_space); }

// ---- the outline: brackets, commas, colons and string starts, found without parsing values ----------

/// One byte of the outline: an opening or closing bracket, a comma, a colon, or the quote opening a string,
/// with its depth (the brackets open around it; a bracket counts as outside itself).
struct Mark {
  std::size_t at = 0;
  char c = 0;
  int depth = 0;
};

struct OutlineState {
  int depth = 0;
  bool in_string = false;
  bool escaped = false;  ///< the last byte was a backslash inside a string
};

/// Byte by byte: for blocks with backslashes and for the tail.
template <typename OnMark>
bool outline_bytes(
    const char* t, std::size_t begin, std::size_t end, int max_depth, OutlineState& st, OnMark& on_mark) {
  for (std::size_t i = begin; i < end; ++i) {
    const char c = t[i];
    if (st.in_string) {
      if (st.escaped) {
        st.escaped = false;
      } else if (c == '\\') {
        st.escaped = true;
      } else if (c == '"') {
        st.in_string = false;
      }
      continue;
    }
    switch (c) {
      case '"':
        st.in_string = true;
        [[fallthrough]];
      case ',':
      case ':':
        if (st.depth <= max_depth && !on_mark(Mark{i, c, st.depth})) return false;
        break;
      case '{':
      case '[':
        if (st.depth <= max_depth && !on_mark(Mark{i, c, st.depth})) return false;
        ++st.depth;
        break;
      case '}':
      case ']':
        --st.depth;
        if (st.depth <= max_depth && !on_mark(Mark{i, c, st.depth})) return false;
        break;
      default:
        break;
    }
  }
  return true;
}

#if defined(__SSE2__)
/// Bit i set where block byte i equals c (after or-ing `fold` into the bytes).
inline std::uint64_t byte_mask(const __m128i (&v)[4], char c, char fold = 0) noexcept {
  const __m128i want = _mm_set1_epi8(c);
  const __m128i f = _mm_set1_epi8(fold);
  std::uint64_t m = 0;
  for (int k = 0; k < 4; ++k) {
    const auto bits = static_cast<std::uint32_t>(_mm_movemask_epi8(_mm_cmpeq_epi8(_mm_or_si128(v[k], f), want)));
    m |= std::uint64_t{bits} << (16 * k);
  }
  return m;
}
#endif

/// Calls on_mark(Mark) for every outline byte of t[begin, end) at depth <= max_depth, in order, from state
/// `st`; false when on_mark returned false. 64 bytes at a time where SSE2 is there: a block without a
/// backslash has its strings from the parity of its quotes (a prefix XOR), and a block deeper than
/// max_depth throughout only counts its brackets.
template <typename OnMark>
bool outline(const char* t, std::size_t begin, std::size_t end, int max_depth, OutlineState& st, OnMark& on_mark) {
  std::size_t i = begin;
#if defined(__SSE2__)
  for (; i + 64 <= end; i += 64) {
    __m128i v[4];
    for (int k = 0; k < 4; ++k) v[k] = _mm_loadu_si128(reinterpret_cast<const __m128i*>(t + i + 16 * k));
    const std::uint64_t backslash = byte_mask(v, '\\');
    if (backslash != 0 || st.escaped) {
      if (!outline_bytes(t, i, i + 64, max_depth, st, on_mark)) return false;
      continue;
    }
    const std::uint64_t quote = byte_mask(v, '"');
    std::uint64_t inside = quote;  // parity of the quotes up to each byte: inside a string, its opening quote too
    for (int shift = 1; shift < 64; shift *= 2) inside ^= inside << shift;
    if (st.in_string) inside = ~inside;
    st.in_string = (inside >> 63) != 0;
    const std::uint64_t opens = byte_mask(v, '{', 0x20) & ~inside;  // '{' and '[' (0x5b | 0x20)
    const std::uint64_t closes = byte_mask(v, '}', 0x20) & ~inside;
    if (st.depth - std::popcount(closes) > max_depth) {
      st.depth += std::popcount(opens) - std::popcount(closes);
      continue;
    }
    std::uint64_t marks = opens | closes | ((byte_mask(v, ',') | byte_mask(v, ':')) & ~inside) | (quote & inside);
    for (; marks != 0; marks &= marks - 1) {
      const std::size_t at = i + static_cast<std::size_t>(std::countr_zero(marks));
      const char c = t[at];
      if (c == '}' || c == ']') --st.depth;
      if (st.depth <= max_depth && !on_mark(Mark{at, c, st.depth})) return false;
      if (c == '{' || c == '[') ++st.depth;
    }
  }
#endif
  return outline_bytes(t, i, end, max_depth, st, on_mark);
}

/// Outlines the whole text window by window, each window's pages given back once outlined when `base`
/// maps the text: the outline keeps none of the text.
template <typename OnMark>
bool outline_text(const char* t, std::size_t n, int max_depth, void* base, OutlineState& st, OnMark& on_mark) {
  constexpr std::size_t kWindow = std::size_t{4} << 20;  // a whole number of pages
  for (std::size_t w = 0; w < n; w += kWindow) {
    if (!outline(t, w, std::min(n, w + kWindow), max_depth, st, on_mark)) return false;
    if (base != nullptr && w + kWindow < n) madvise(base, w + kWindow, MADV_DONTNEED);
  }
  return true;
}

}  // namespace

JsonFile::Mapping::~Mapping() {
  if (base != nullptr) munmap(base, size);
}

JsonFile::JsonFile(const std::filesystem::path& path, std::string display, std::size_t piece_bytes)
    : name_(display.empty() ? path.string() : std::move(display)), piece_bytes_(piece_bytes) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) throw ParseError(name_, 0, 0, "no such file");
  const int fd = open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) throw ParseError(name_, 0, 0, fmt::format("cannot read: {}", std::strerror(errno)));
  struct stat st {};
  const std::size_t size = fstat(fd, &st) == 0 ? static_cast<std::size_t>(st.st_size) : 0;
  if (size > 0) mapping_.base = map_padded(fd, size, size <= piece_bytes_, mapping_.size);
  close(fd);
  if (mapping_.base != nullptr) {
    writable_ = static_cast<char*>(mapping_.base);
    text_ = simdjson::padded_string_view(writable_, size, mapping_.size);
  } else {
    if (const auto error = simdjson::padded_string::load(path.string()).get(owned_); error != simdjson::SUCCESS) {
      throw ParseError(name_, 0, 0, fmt::format("cannot read: {}", simdjson::error_message(error)));
    }
    writable_ = owned_.data();
    text_ = owned_;
  }
}

JsonFile::JsonFile(std::string_view text, std::string name, std::size_t piece_bytes)
    : name_(std::move(name)), piece_bytes_(piece_bytes), owned_(text), text_(owned_) {
  writable_ = owned_.data();
}

simdjson::ondemand::document& JsonFile::document() {
  if (!whole_) {
    restore_piece();
    if (const auto error = parser_.iterate(text_).get(doc_); error != simdjson::SUCCESS) {
      throw ParseError(name_, 0, 0, fmt::format("not JSON: {}", simdjson::error_message(error)));
    }
    whole_ = true;
  }
  return doc_;
}

void JsonFile::restore_piece() {
  if (!has_replaced_) return;
  writable_[replaced_.first] = replaced_first_;
  writable_[replaced_.last] = replaced_last_;
  has_replaced_ = false;
}

simdjson::ondemand::document& JsonFile::parse_piece(Piece piece, char open, char close) {
  restore_piece();
  if (mapping_.base != nullptr) {
    // The pages wholly before the piece are read: given back (a private mapping's page not written to is
    // the page cache's; one written to is a copy, dropped here too).
    const auto page = static_cast<std::size_t>(sysconf(_SC_PAGESIZE));
    const std::size_t upto = piece.first / page * page;
    if (upto > released_) {
      madvise(static_cast<char*>(mapping_.base) + released_, upto - released_, MADV_DONTNEED);
      released_ = upto;
    }
  }
  if (open != 0) {
    replaced_ = piece;
    replaced_first_ = writable_[piece.first];
    replaced_last_ = writable_[piece.last];
    writable_[piece.first] = open;
    writable_[piece.last] = close;
    has_replaced_ = true;
  }
  whole_ = false;
  const simdjson::padded_string_view view(text_.data() + piece.first, piece.last - piece.first + 1,
                                          text_.capacity() - piece.first);
  if (const auto error = parser_.iterate(view).get(doc_); error != simdjson::SUCCESS) {
    fail(fmt::format("not JSON: {}", simdjson::error_message(error)), text_.data() + piece.first);
  }
  return doc_;
}

std::vector<JsonFile::Piece> JsonFile::array_pieces() {
  const std::size_t n = text_.size();
  if (n <= piece_bytes_) return {};
  const char* t = text_.data();
  std::vector<Piece> pieces;
  bool root = false, closed = false, bad = false;
  std::size_t first = 0, close_at = 0;
  const auto on_mark = [&](const Mark& m) {
    if (closed || m.depth < 0) return !(bad = true);
    if (!root) {
      if (m.c != '[' || !all_space(t, m.at)) return !(bad = true);
      root = true;
      first = m.at;
    } else if (m.depth == 0) {
      if (m.c != ']') return !(bad = true);
      pieces.push_back({first, m.at});
      closed = true;
      close_at = m.at;
    } else if (m.depth == 1 && m.c == ',' && m.at - first >= piece_bytes_) {
      pieces.push_back({first, m.at});
      first = m.at;
    }
    return true;
  };
  OutlineState st;
  if (!outline_text(t, n, 1, mapping_.base, st, on_mark) || bad || !closed || st.in_string ||
      !all_space(t + close_at + 1, n - close_at - 1)) {
    return {};
  }
  return pieces;
}

JsonFile::ObjectOutline JsonFile::object_outline(std::string_view inner) {
  const std::size_t n = text_.size();
  if (n <= piece_bytes_) return {};
  const char* t = text_.data();
  ObjectOutline out;
  enum class State { kRoot, kKey, kColon, kValue, kAfterValue, kDone } state = State::kRoot;
  bool bad = false, in_inner = false, found_inner = false;
  std::size_t piece_first = 0, close_at = 0;
  ObjectOutline::Member member;
  const auto end_member = [&](std::size_t separator, State next) {
    std::size_t last = separator;
    while (last > member.value_first && is_space(t[last - 1])) --last;
    member.value_last = last - 1;
    out.members.push_back(member);
    state = next;
    if (next == State::kDone) close_at = separator;
    return true;
  };
  const auto on_mark = [&](const Mark& m) {
    if (m.depth < 0) return !(bad = true);
    switch (state) {
      case State::kRoot:
        if (m.c != '{' || m.depth != 0 || !all_space(t, m.at)) return !(bad = true);
        state = State::kKey;
        return true;
      case State::kKey: {
        if (m.c == '}' && m.depth == 0 && out.members.empty()) {
          state = State::kDone;
          close_at = m.at;
          return true;
        }
        if (m.c != '"' || m.depth != 1) return !(bad = true);
        const char* key = t + m.at + 1;
        const auto* end = static_cast<const char*>(std::memchr(key, '"', n - m.at - 1));
        // An escape in a key: read whole, which compares keys unescaped; a key given twice: read whole,
        // which names it.
        if (end == nullptr || std::memchr(key, '\\', static_cast<std::size_t>(end - key)) != nullptr) {
          return !(bad = true);
        }
        member = {};
        member.key = std::string_view(key, static_cast<std::size_t>(end - key));
        for (const ObjectOutline::Member& seen : out.members) {
          if (seen.key == member.key) return !(bad = true);
        }
        state = State::kColon;
        return true;
      }
      case State::kColon: {
        if (m.c != ':' || m.depth != 1) return !(bad = true);
        std::size_t v = m.at + 1;
        while (v < n && is_space(t[v])) ++v;
        member.value_first = v;
        if (member.key == inner) {
          if (v >= n || t[v] != '{') return !(bad = true);
          found_inner = true;
        }
        state = State::kValue;
        return true;
      }
      case State::kValue:
        if (m.depth >= 2) {
          if (in_inner && m.depth == 2 && m.c == ',' && m.at - piece_first >= piece_bytes_) {
            out.inner_pieces.push_back({piece_first, m.at});
            piece_first = m.at;
          }
          return true;
        }
        if ((m.c == '{' || m.c == '[') && m.at == member.value_first) {
          in_inner = member.key == inner;
          piece_first = m.at;
          return true;
        }
        if ((m.c == '}' || m.c == ']') && m.depth == 1) {  // the value's container closes
          if (in_inner) out.inner_pieces.push_back({piece_first, m.at});
          in_inner = false;
          member.value_last = m.at;
          out.members.push_back(member);
          state = State::kAfterValue;
          return true;
        }
        if (m.c == '"' && m.depth == 1 && m.at == member.value_first) return true;  // a string value
        if (m.c == ',' && m.depth == 1) return end_member(m.at, State::kKey);
        if (m.c == '}' && m.depth == 0) return end_member(m.at, State::kDone);
        return !(bad = true);
      case State::kAfterValue:
        if (m.c == ',' && m.depth == 1) {
          state = State::kKey;
          return true;
        }
        if (m.c == '}' && m.depth == 0) {
          state = State::kDone;
          close_at = m.at;
          return true;
        }
        return !(bad = true);
      case State::kDone:
        break;
    }
    return !(bad = true);
  };
  OutlineState st;
  if (!outline_text(t, n, 2, mapping_.base, st, on_mark) || bad || state != State::kDone || !found_inner ||
      st.in_string || !all_space(t + close_at + 1, n - close_at - 1)) {
    return {};
  }
  return out;
}

void JsonFile::expect_end() {
  // After the value, the parser's position is past the last token unless another value follows.
  const char* at = nullptr;
  if (doc_.current_location().get(at) != simdjson::SUCCESS) return;
  fail("unexpected content after the JSON value: a file holds one JSON value (Python's json.load: \"Extra data\")");
}

std::array<int, 2> JsonFile::line_column(std::size_t offset) const noexcept {
  offset = std::min(offset, text_.size());
  const char* begin = text_.data();
  const char* end = begin + offset;
  int line = 1;
  const char* line_start = begin;
  for (const char* p = begin; p < end; ++p) {
    if (*p == '\n') {
      ++line;
      line_start = p + 1;
    }
  }
  return {line, static_cast<int>(end - line_start) + 1};
}

void JsonFile::fail(const std::string& message, const char* at) {
  if (at == nullptr) {
    const char* where = nullptr;
    if (doc_.current_location().get(where) == simdjson::SUCCESS) at = where;
  }
  if (at != nullptr && at >= text_.data() && at <= text_.data() + text_.size()) {
    const auto [line, column] = line_column(static_cast<std::size_t>(at - text_.data()));
    throw ParseError(name_, line, column, message);
  }
  throw ParseError(name_, 0, 0, message);
}

std::string Where::str() const {
  return key.empty() ? fmt::format("{} {}", kind, index) : fmt::format("{} {}: '{}'", kind, index, key);
}

std::string_view key_of(JsonFile& file, simdjson::ondemand::field& field, const Where& where) {
  // The key's bytes as the file has them (no copy): a key with an escape is compared unescaped.
  const char* raw = field.key().raw();
  std::size_t len = 0;
  while (raw[len] != '"' && raw[len] != '\\') ++len;
  std::string_view key(raw, len);
  if (raw[len] == '\\' && field.unescaped_key().get(key) != simdjson::SUCCESS) {
    file.fail(fmt::format("{}: a key is not a string", where.str()));
  }
  return key;
}

void check_unique_keys(JsonFile& file, simdjson::ondemand::object& object, const Where& where) {
  // Records have a dozen keys: a linear scan over those seen beats hashing them.
  std::array<std::string_view, 24> small{};
  std::vector<std::string_view> more;
  std::size_t n = 0;
  for (auto f : object) {
    simdjson::ondemand::field field;
    if (std::move(f).get(field) != simdjson::SUCCESS) file.fail(fmt::format("{}: a key is not a string", where.str()));
    const std::string_view key = key_of(file, field, where);
    const auto same = [&](std::string_view k) { return k == key; };
    if (std::any_of(small.begin(), small.begin() + static_cast<std::ptrdiff_t>(std::min(n, small.size())), same) ||
        std::any_of(more.begin(), more.end(), same)) {
      file.fail(fmt::format("{}: key '{}' is given twice", where.str(), key));
    }
    if (n < small.size()) {
      small[n] = key;
    } else {
      more.push_back(key);
    }
    ++n;
  }
  bool ok = false;
  if (object.reset().get(ok) != simdjson::SUCCESS) file.fail(fmt::format("{}: cannot re-read the object", where.str()));
}

double finite_number(JsonFile& file, simdjson::ondemand::value value, const Where& where) {
  double x = 0.0;
  if (value.get_double().get(x) != simdjson::SUCCESS) file.fail(fmt::format("{}: expected a number", where.str()));
  if (!std::isfinite(x)) file.fail(fmt::format("{}: expected a finite number", where.str()));
  return x;
}

double finite_number_or_nan(JsonFile& file, simdjson::ondemand::value value, const Where& where) {
  std::string_view raw = value.raw_json_token();  // may carry the whitespace after it
  while (!raw.empty() && (raw.back() == ' ' || raw.back() == '\n' || raw.back() == '\r' || raw.back() == '\t')) {
    raw.remove_suffix(1);
  }
  if (raw == "NaN") return std::numeric_limits<double>::quiet_NaN();
  return finite_number(file, value, where);
}

std::string string_of(simdjson::ondemand::value value) { return std::string(std::string_view(value.get_string())); }

}  // namespace mot3d::io::detail
