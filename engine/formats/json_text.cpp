#include "engine/formats/json_text.hpp"

#include <cstddef>
#include <unordered_set>
#include <vector>

namespace strapgrav {

namespace {

using nlohmann::json;

/// Where the parser is: one frame per open object or array, so that an error
/// can name its field ("reference[0].g_mgal") and duplicate keys are seen.
class PathTracker {
 public:
  /// The parser callback (nlohmann::json::parser_callback_t): follows the
  /// path and throws InputError for a duplicate key or a NUL in a string.
  bool on_event(json::parse_event_t event, const json& parsed) {
    switch (event) {
      case json::parse_event_t::object_start:
      case json::parse_event_t::array_start:
        frames_.push_back(Frame{event == json::parse_event_t::array_start, {}, 0, {}});
        break;
      case json::parse_event_t::key: on_key(parsed.get_ref<const std::string&>()); break;
      case json::parse_event_t::value:
        if (parsed.is_string() && parsed.get_ref<const std::string&>().find('\0') != std::string::npos)
          fail(path(), "holds a NUL character (\\u0000)");
        element_done();
        break;
      case json::parse_event_t::object_end:
      case json::parse_event_t::array_end:
        if (!frames_.empty()) frames_.pop_back();
        element_done();
        break;
    }
    return true;
  }

  /// The path of the element being parsed ("" at the top level).
  [[nodiscard]] std::string path() const {
    std::string out;
    for (const Frame& f : frames_) {
      if (f.array)
        out.append("[").append(std::to_string(f.index)).append("]");
      else if (!f.key.empty())
        out.append(out.empty() ? "" : ".").append(f.key);
    }
    return out;
  }

  /// Throws InputError for the element at `field`, naming the text.
  [[noreturn]] void fail(const std::string& field, const std::string& reason) const {
    if (field.empty()) throw InputError(what_ + ": " + reason);
    throw InputError(field, reason + " (in " + what_ + ")");
  }

  explicit PathTracker(std::string what) : what_(std::move(what)) {}

 private:
  struct Frame {
    bool array;                            ///< an array (else an object)
    std::string key;                       ///< the object's current key
    std::size_t index;                     ///< the array's current element
    std::unordered_set<std::string> keys;  ///< the object's keys so far
  };
  std::vector<Frame> frames_;
  std::string what_;

  void on_key(const std::string& key) {
    Frame& f = frames_.back();
    f.key = key;
    if (key.find('\0') != std::string::npos) {
      // Named with the NUL written out: what() is read as a C string.
      std::string shown;
      for (char ch : key) shown.append(ch == '\0' ? std::string("\\u0000") : std::string(1, ch));
      f.key = shown;
      fail(path(), "key holds a NUL character (\\u0000)");
    }
    // RFC 8259 §4: names "SHOULD be unique"; a repeated one is a mistake
    // (which value was meant?) that nlohmann::json would settle silently.
    if (!f.keys.insert(key).second) fail(path(), "duplicate key");
  }

  void element_done() {
    if (!frames_.empty() && frames_.back().array) ++frames_.back().index;
  }
};

}  // namespace

nlohmann::json parse_json_text(const std::string& text, const std::string& what) {
  PathTracker tracker(what);
  const json::parser_callback_t follow = [&tracker](int, json::parse_event_t event, json& parsed) {
    return tracker.on_event(event, parsed);
  };
  try {
    return json::parse(text, follow, /*allow_exceptions=*/true, /*ignore_comments=*/true);
  } catch (const json::parse_error& e) {
    throw InputError(what + ": invalid JSON: " + e.what());
  } catch (const json::out_of_range& e) {
    // id 406: "number overflow parsing '1e999'"; the tracker is at its element.
    const std::string m = e.what();
    const auto q = m.find('\'');
    const std::string number = q == std::string::npos ? m : m.substr(q);
    tracker.fail(tracker.path(), "number beyond the range of a double (" + number + ")");
  }
}

}  // namespace strapgrav
