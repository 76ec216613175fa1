#include "spec/json_file.hpp"

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <memory>
#include <set>
#include <system_error>
#include <vector>

#include "spec/error.hpp"
#include "spec/json_pointer_util.hpp"

namespace rpbc::spec {
namespace {

using json = nlohmann::json;

std::string describe_limit(std::size_t bytes) {
  constexpr std::size_t kMiB = 1024 * 1024;
  if (bytes % kMiB == 0 && bytes > 0) return std::to_string(bytes / kMiB) + " MiB";
  return std::to_string(bytes) + " bytes";
}

constexpr const char* kDuplicateKey = "duplicate key \"";

const char* type_name(const json& v) {
  return v.is_number() ? "number" : v.type_name();
}

// Tracks where the parser is so that duplicate keys and excessive depth can be reported with a
// JSON pointer. One frame per open container: objects remember their keys, arrays their index.
class PathTracker {
 public:
  explicit PathTracker(const std::string& file) : file_(file) {}

  bool on_event(int depth, json::parse_event_t event, const json& parsed) {
    switch (event) {
      case json::parse_event_t::object_start:
      case json::parse_event_t::array_start:
        next_element();
        // depth counts the enclosing containers, so this container is level depth + 1.
        if (depth + 1 > kMaxJsonDepth) {
          throw UserError(
              file_, current_pointer(),
              "JSON nesting is deeper than " + std::to_string(kMaxJsonDepth) + " levels");
        }
        frames_.push_back(Frame{event == json::parse_event_t::object_start, {}, {}, 0, false});
        break;
      case json::parse_event_t::object_end:
      case json::parse_event_t::array_end:
        frames_.pop_back();
        break;
      case json::parse_event_t::key: {
        Frame& f = frames_.back();
        const auto& key = parsed.get_ref<const std::string&>();
        if (!f.keys.insert(key).second) {
          throw UserError(file_, pointer_append(parent_pointer(), key), kDuplicateKey + key + "\"",
                          "each key may appear only once in an object");
        }
        f.key = key;
        break;
      }
      case json::parse_event_t::value:
        next_element();
        break;
    }
    return true;
  }

 private:
  struct Frame {
    bool is_object;
    std::set<std::string> keys;
    std::string key;    // current key (objects)
    std::size_t index;  // current index (arrays)
    bool started;       // arrays: whether index points at an element yet
  };

  // A new value begins: inside an array it is the next element.
  void next_element() {
    if (frames_.empty() || frames_.back().is_object) return;
    Frame& f = frames_.back();
    if (f.started) {
      ++f.index;
    } else {
      f.started = true;
    }
  }

  std::string token(const Frame& f) const {
    return f.is_object ? pointer_append("", f.key) : pointer_append("", f.index);
  }

  // Pointer to the innermost open container.
  std::string parent_pointer() const {
    std::string p;
    for (std::size_t i = 0; i + 1 < frames_.size(); ++i) p += token(frames_[i]);
    return p;
  }

  // Pointer to the value being parsed now (the current element of the innermost container).
  std::string current_pointer() const {
    std::string p;
    for (const auto& f : frames_) p += token(f);
    return p;
  }

  const std::string& file_;
  std::vector<Frame> frames_;
};

// Parses text with duplicate keys and excessive depth refused (UserError naming file_label and
// the pointer); nlohmann's own exceptions for malformed text pass through.
json parse_tracked(std::string_view text, const std::string& file_label) {
  PathTracker tracker(file_label);
  return json::parse(
      text.begin(), text.end(),
      [&tracker](int depth, json::parse_event_t event, json& parsed) {
        return tracker.on_event(depth, event, parsed);
      },
      /*allow_exceptions=*/true, /*ignore_comments=*/false);
}

// nlohmann reports a 1-based byte count; turn it into a 1-based line and column.
std::pair<std::size_t, std::size_t> line_column(std::string_view text, std::size_t byte) {
  const std::size_t pos = std::min(byte == 0 ? 0 : byte - 1, text.size());
  const std::string_view before = text.substr(0, pos);
  const std::size_t line =
      1 + static_cast<std::size_t>(std::count(before.begin(), before.end(), '\n'));
  const std::size_t last_nl = before.rfind('\n');
  const std::size_t column = last_nl == std::string_view::npos ? pos + 1 : pos - last_nl;
  return {line, column};
}

// nlohmann's message is "[json.exception.parse_error.101] parse error at line 1, column 5:
// syntax error ..."; keep only the part after the location, we print our own.
std::string parse_error_detail(const std::string& what) {
  const std::size_t at = what.find("parse error");
  const std::size_t colon = what.find(": ", at == std::string::npos ? 0 : at);
  return colon == std::string::npos ? what : what.substr(colon + 2);
}

}  // namespace

json parse_json_text(std::string_view text, const std::string& file_label) {
  json doc;
  try {
    doc = parse_tracked(text, file_label);
  } catch (const json::parse_error& e) {
    const auto [line, column] = line_column(text, e.byte);
    throw UserError(file_label, "",
                    "invalid JSON at line " + std::to_string(line) + ", column " +
                        std::to_string(column) + ": " + parse_error_detail(e.what()));
  } catch (const json::out_of_range& e) {
    // A number literal beyond double's range (found by fuzzing: 1e1100 aborted rpbc).
    const std::string what = e.what();
    const std::size_t bracket = what.find("] ");
    std::string where;
    // The message quotes the literal ("number overflow parsing '1e400'"): find it for the user.
    const std::size_t open = what.find('\''), close = what.rfind('\'');
    if (open != std::string::npos && close > open + 1) {
      const std::size_t at = text.find(what.substr(open + 1, close - open - 1));
      if (at != std::string_view::npos) {
        const auto [line, column] = line_column(text, at + 1);
        where = " at line " + std::to_string(line) + ", column " + std::to_string(column);
      }
    }
    throw UserError(file_label, "",
                    "invalid JSON" + where + ": " +
                        (bracket == std::string::npos ? what : what.substr(bracket + 2)),
                    "numbers must lie within ±1.8e308");
  }
  if (!doc.is_object()) {
    throw UserError(file_label, "",
                    std::string("the top level must be a JSON object, got ") + type_name(doc));
  }
  return doc;
}

std::string first_duplicate_key(std::string_view text) {
  try {
    (void)parse_tracked(text, "");  // only the keys matter
  } catch (const UserError& e) {
    if (e.message().rfind(kDuplicateKey, 0) == 0) return e.pointer();
  } catch (const json::exception&) {
  }
  return "";
}

json load_json_file(const std::filesystem::path& path, std::size_t max_bytes) {
  const std::string label = path.string();
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) {
    throw UserError(
        label, "",
        "cannot open file: " + std::make_error_code(std::errc::is_a_directory).message());
  }
  std::unique_ptr<std::FILE, int (*)(std::FILE*)> file(std::fopen(path.c_str(), "rb"),
                                                       &std::fclose);
  if (!file) {
    throw UserError(label, "", "cannot open file: " + std::generic_category().message(errno));
  }
  // Read at most max_bytes + 1 so that special files without a size are bounded too.
  std::string text;
  char buffer[65536];
  while (true) {
    const std::size_t n = std::fread(buffer, 1, sizeof buffer, file.get());
    if (n == 0) break;
    if (text.size() + n > max_bytes) {
      throw UserError(label, "", "file is larger than the limit of " + describe_limit(max_bytes),
                      "rpbc input files are small JSON documents; check the path");
    }
    text.append(buffer, n);
  }
  if (std::ferror(file.get())) {
    throw UserError(label, "", "cannot read file: " + std::generic_category().message(errno));
  }
  return parse_json_text(text, label);
}

}  // namespace rpbc::spec
