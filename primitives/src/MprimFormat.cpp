#include "latnav/primitives/MprimFormat.hpp"

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <exception>
#include <map>
#include <memory>
#include <optional>
#include <system_error>
#include <utility>
#include <vector>

#include "latnav/core/AtomicFile.hpp"
#include "latnav/core/Pose2.hpp"

namespace latnav::primitives {

namespace {

//! Upper bound on numberofangles: keeps a corrupt header from allocating gigabytes.
constexpr int kMaxAngles = 1 << 16;
constexpr double kMaxCostMultiplier = 10000.0;
//! The angle table is printed with 8 decimals (rounding error <= 5e-9): a table this close to
//! a known exact heading set is read as that set.
constexpr double kAngleTableTolerance_rad = 1e-8;

//! Thrown inside this file only; parseMprim turns it into an Error.
struct ParseFailure {
  std::string message;
};

struct Line {
  int number = 0;
  std::string_view text;  // without the line break
  std::vector<std::string_view> tokens;
};

bool isSpace(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\v' || c == '\f'; }

std::vector<std::string_view> splitTokens(std::string_view s) {
  std::vector<std::string_view> tokens;
  std::size_t i = 0;
  while (i < s.size()) {
    while (i < s.size() && isSpace(s[i])) ++i;
    const std::size_t begin = i;
    while (i < s.size() && !isSpace(s[i])) ++i;
    if (i > begin) tokens.push_back(s.substr(begin, i - begin));
  }
  return tokens;
}

std::string_view stripLeadingPlus(std::string_view token) {
  return token.size() > 1 && token[0] == '+' ? token.substr(1) : token;
}

std::optional<int> parseInteger(std::string_view token) {
  token = stripLeadingPlus(token);
  int value = 0;
  const auto [end, ec] = std::from_chars(token.data(), token.data() + token.size(), value);
  if (ec != std::errc() || end != token.data() + token.size()) return std::nullopt;
  return value;
}

//! Any floating-point token, NaN and infinity included (the caller says why those are wrong).
std::optional<double> parseNumber(std::string_view token) {
  token = stripLeadingPlus(token);
  double value = 0.0;
  const auto [end, ec] = std::from_chars(token.data(), token.data() + token.size(), value);
  if (ec != std::errc() || end != token.data() + token.size()) return std::nullopt;
  return value;
}

//! Locale-independent printf("%.*f").
std::string fixed(double value, int decimals) {
  std::array<char, 512> buf{};
  const auto [end, ec] = std::to_chars(buf.data(), buf.data() + buf.size(), value, std::chars_format::fixed, decimals);
  if (ec != std::errc()) return std::to_string(value);
  return {buf.data(), end};
}

//! Shortest text that reads back as the same double ("1", "50", "1.5").
std::string shortest(double value) {
  std::array<char, 64> buf{};
  const auto [end, ec] = std::to_chars(buf.data(), buf.data() + buf.size(), value);
  if (ec != std::errc()) return std::to_string(value);
  return {buf.data(), end};
}

std::string quoted(std::string_view s) { return "'" + std::string(s) + "'"; }

//! "resolution_m:" -> "resolution_m", for "resolution_m must be ..." in messages.
std::string keyName(std::string_view key) {
  if (key.ends_with(':')) key.remove_suffix(1);
  return std::string(key);
}

//! Where a primitive came from, to put line numbers into validate()'s messages.
struct PrimitiveOrigin {
  int id = 0;
  int startHeading = 0;
  int line = 0;
};

class MprimParser {
 public:
  MprimParser(std::string_view text, const std::string& source) : source_(source) {
    int number = 0;
    std::size_t pos = 0;
    while (pos <= text.size()) {
      std::size_t end = text.find('\n', pos);
      if (end == std::string_view::npos) end = text.size();
      ++number;
      Line line;
      line.number = number;
      line.text = text.substr(pos, end - pos);
      while (!line.text.empty() && isSpace(line.text.back())) line.text.remove_suffix(1);
      line.tokens = splitTokens(line.text);
      if (!line.tokens.empty()) lines_.push_back(std::move(line));
      if (end == text.size()) break;
      pos = end + 1;
    }
    // A final line break ends the last line; it does not start another one.
    lastLineNumber_ = (!text.empty() && text.back() == '\n') ? number - 1 : number;
  }

  MotionPrimitiveSet parse() {
    const Line& resolutionLine = peekOrFail("resolution_m:");
    const double resolution = numberValue("resolution_m:");
    if (!(resolution > 0)) fail(resolutionLine.number, "resolution_m must be > 0, got " + shortest(resolution));

    std::optional<double> minTurningRadius;
    if (nextKeyIs("min_turning_radius_m:")) {
      const int line = peek()->number;
      minTurningRadius = numberValue("min_turning_radius_m:");
      if (*minTurningRadius < 0) fail(line, "min_turning_radius_m must be >= 0, got " + shortest(*minTurningRadius));
    }

    const int anglesLine = peekOrFail("numberofangles:").number;
    const int angleCount = intValue("numberofangles:");
    if (angleCount < 1 || angleCount > kMaxAngles)
      fail(anglesLine,
           "numberofangles must be in [1, " + std::to_string(kMaxAngles) + "], got " + std::to_string(angleCount));
    HeadingSet headings = nextTokenStartsWith("angle:") ? angleTable(angleCount) : HeadingSet::uniform(angleCount);

    const int totalLine = peekOrFail("totalnumberofprimitives:").number;
    const int total = intValue("totalnumberofprimitives:");
    if (total < 0) fail(totalLine, "totalnumberofprimitives must be >= 0, got " + std::to_string(total));

    std::vector<MotionPrimitive> primitives;
    primitives.reserve(std::min<std::size_t>(static_cast<std::size_t>(total), lines_.size()));
    for (int k = 0; k < total; ++k) {
      if (peek() == nullptr)
        fail(totalLine, "totalnumberofprimitives says " + std::to_string(total) + " but the file ends after " +
                            std::to_string(k) + " primitive" + (k == 1 ? "" : "s"));
      primitives.push_back(primitive(k, total, headings));
    }
    if (const Line* extra = peek())
      fail(extra->number, "totalnumberofprimitives (line " + std::to_string(totalLine) + ") says " +
                              std::to_string(total) + ", but more follows: " + quoted(extra->text));

    MotionPrimitiveSet set(resolution, std::move(headings), std::move(primitives));
    set.minTurningRadius_m = minTurningRadius;
    set.source = source_;
    const core::Status valid = set.validate();
    if (!valid) throw ParseFailure{withLineNumber(valid.error().message)};
    return set;
  }

 private:
  [[noreturn]] void fail(int line, const std::string& what) const {
    std::string message = source_ + ":" + std::to_string(line) + ": ";
    if (!context_.empty()) message += context_ + ": ";
    throw ParseFailure{message + what};
  }

  const Line* peek() const { return next_ < lines_.size() ? &lines_[next_] : nullptr; }

  const Line& peekOrFail(std::string_view expected) const {
    const Line* line = peek();
    if (line == nullptr) fail(lastLineNumber_, "expected " + quoted(expected) + " but the file ends");
    return *line;
  }

  bool nextKeyIs(std::string_view key) const {
    const Line* line = peek();
    return line != nullptr && line->tokens.front() == key;
  }

  bool nextTokenStartsWith(std::string_view prefix) const {
    const Line* line = peek();
    return line != nullptr && line->tokens.front().starts_with(prefix);
  }

  //! The next line, which must start with `key`.
  const Line& keyLine(std::string_view key) {
    const Line& line = peekOrFail(key);
    if (line.tokens.front() != key)
      fail(line.number, "expected " + quoted(key) + " got " + quoted(line.tokens.front()));
    ++next_;
    return line;
  }

  //! The line after its first token, for "got ..." in messages.
  static std::string rest(const Line& line) {
    if (line.tokens.size() < 2) return "nothing";
    const auto offset = static_cast<std::size_t>(line.tokens[1].data() - line.text.data());
    return quoted(line.text.substr(offset));
  }

  int intValue(std::string_view key) {
    const Line& line = keyLine(key);
    std::optional<int> value;
    if (line.tokens.size() == 2) value = parseInteger(line.tokens[1]);
    if (!value) fail(line.number, "expected an integer after " + quoted(key) + ", got " + rest(line));
    return *value;
  }

  double numberValue(std::string_view key) {
    const Line& line = keyLine(key);
    std::optional<double> value;
    if (line.tokens.size() == 2) value = parseNumber(line.tokens[1]);
    if (!value) fail(line.number, "expected a number after " + quoted(key) + ", got " + rest(line));
    if (!std::isfinite(*value))
      fail(line.number, keyName(key) + " must be a finite number, got " + quoted(line.tokens[1]));
    return *value;
  }

  HeadingSet angleTable(int count) {
    std::vector<double> angles;
    int firstLine = 0;
    for (int i = 0; i < count; ++i) {
      const std::string key = "angle:" + std::to_string(i);
      const Line* line = peek();
      if (line == nullptr || !line->tokens.front().starts_with("angle:"))
        fail(line != nullptr ? line->number : lastLineNumber_,
             "the angle table has " + std::to_string(i) + " of the " + std::to_string(count) +
                 " entries numberofangles asks for: expected " + quoted(key) + ", got " +
                 (line != nullptr ? quoted(line->tokens.front()) : std::string("the end of the file")));
      if (line->tokens.front() != key)
        fail(line->number, "expected " + quoted(key) + " (the table lists headings 0.." + std::to_string(count - 1) +
                               " in order), got " + quoted(line->tokens.front()));
      if (i == 0) firstLine = line->number;
      const double angle = numberValue(key);
      if (angle < 0 || angle >= core::kTwoPi) fail(line->number, key + " must be in [0, 2pi), got " + shortest(angle));
      if (i > 0 && angle <= angles.back())
        fail(line->number, key + " (" + shortest(angle) + ") must be greater than angle:" + std::to_string(i - 1) +
                               " (" + shortest(angles.back()) + ")");
      angles.push_back(angle);
    }
    auto matches = [&angles](const HeadingSet& h) {
      for (int i = 0; i < h.count(); ++i)
        if (std::fabs(h.angle(i) - angles[static_cast<std::size_t>(i)]) > kAngleTableTolerance_rad) return false;
      return true;
    };
    if (HeadingSet uniform = HeadingSet::uniform(count); matches(uniform)) return uniform;
    if (count % 8 == 0) {
      HeadingSet grid = HeadingSet::gridAligned(count).value();
      if (matches(grid)) return grid;
    }
    core::Expected<HeadingSet> table = HeadingSet::fromAngles(std::move(angles));
    if (!table) fail(firstLine, "angle table: " + table.error().message);
    return std::move(table).value();
  }

  MotionPrimitive primitive(int index, int total, const HeadingSet& headings) {
    context_.clear();
    const Line& idLine = peekOrFail("primID:");
    if (idLine.tokens.front() != "primID:") {
      std::string hint;
      if (parseNumber(idLine.tokens.front()) && lastPoseCount_ > 0)
        hint = " (a pose line: the previous primitive's intermediateposes says " + std::to_string(lastPoseCount_) +
               " but more poses follow)";
      fail(idLine.number, "primitive " + std::to_string(index + 1) + " of " + std::to_string(total) + ": expected " +
                              quoted("primID:") + " got " + quoted(idLine.tokens.front()) + hint);
    }
    MotionPrimitive p;
    p.id = intValue("primID:");
    context_ = "primitive " + std::to_string(p.id);

    const int startLine = peekOrFail("startangle_c:").number;
    p.startHeading = intValue("startangle_c:");
    const int n = headings.count();
    if (p.startHeading < 0 || p.startHeading >= n)
      fail(startLine,
           "startangle_c " + std::to_string(p.startHeading) + " out of range [0, " + std::to_string(n) + ")");
    context_ += " (start heading " + std::to_string(p.startHeading) + ")";
    const auto [it, inserted] = firstLineOf_.try_emplace({p.startHeading, p.id}, idLine.number);
    if (!inserted)
      fail(idLine.number, "duplicate primID " + std::to_string(p.id) + " for start heading " +
                              std::to_string(p.startHeading) + " (first defined at line " + std::to_string(it->second) +
                              ")");
    origins_.push_back({p.id, p.startHeading, idLine.number});

    const Line& endLine = keyLine("endpose_c:");
    std::array<int, 3> end{};
    bool ok = endLine.tokens.size() == 4;
    for (std::size_t i = 0; ok && i < 3; ++i) {
      const std::optional<int> v = parseInteger(endLine.tokens[i + 1]);
      ok = v.has_value();
      if (ok) end[i] = *v;
    }
    if (!ok) fail(endLine.number, "expected 3 integers 'dx dy thetabin' after 'endpose_c:', got " + rest(endLine));
    p.dx = end[0];
    p.dy = end[1];
    p.endHeading = headings.wrap(end[2]);

    const int costLine = peekOrFail("additionalactioncostmult:").number;
    p.costMultiplier = numberValue("additionalactioncostmult:");
    if (!(p.costMultiplier > 0))
      fail(costLine, "additionalactioncostmult must be > 0, got " + shortest(p.costMultiplier));
    // SBPL's own sets use 1 .. 50; 1e308 overflowed every cost and made plan run without end
    // (issue 19, scripts/mutate-cli.py).
    if (!(p.costMultiplier <= kMaxCostMultiplier))
      fail(costLine, "additionalactioncostmult must be at most " + shortest(kMaxCostMultiplier) + ", got " +
                         shortest(p.costMultiplier));
    if (nextKeyIs("turning_radius:")) p.turningRadius_m = numberValue("turning_radius:");

    const int countLine = peekOrFail("intermediateposes:").number;
    const int count = intValue("intermediateposes:");
    if (count < 2)
      fail(countLine,
           "intermediateposes must be at least 2 (the start and the end pose), got " + std::to_string(count));
    lastPoseCount_ = count;
    p.poses.reserve(std::min<std::size_t>(static_cast<std::size_t>(count), lines_.size() - next_));
    for (int i = 0; i < count; ++i) {
      const std::string which = "pose " + std::to_string(i + 1) + " of " + std::to_string(count);
      const Line* line = peek();
      if (line == nullptr)
        fail(lastLineNumber_, which + ": expected 3 numbers 'x y theta', but the file ends (intermediateposes says " +
                                  std::to_string(count) + ", " + std::to_string(i) + " follow)");
      std::array<double, 3> v{};
      bool numeric = line->tokens.size() == 3;
      for (std::size_t j = 0; numeric && j < 3; ++j) {
        const std::optional<double> x = parseNumber(line->tokens[j]);
        numeric = x.has_value();
        if (numeric) v[j] = *x;
      }
      if (!numeric) {
        std::string hint;
        if (line->tokens.front().ends_with(':'))
          hint = " (intermediateposes says " + std::to_string(count) + " but only " + std::to_string(i) + " follow)";
        fail(line->number, which + ": expected 3 numbers 'x y theta', got " + quoted(line->text) + hint);
      }
      for (std::size_t j = 0; j < 3; ++j)
        if (!std::isfinite(v[j]))
          fail(line->number,
               which + ": " + quoted(line->tokens[j]) + " is not a finite number (in " + quoted(line->text) + ")");
      p.poses.push_back({v[0], v[1], v[2]});
      ++next_;
    }
    computeDerivedFields(p);
    context_.clear();
    return p;
  }

  //! validate() names a primitive as "<source>: primitive <id> (start heading <h>): ...";
  //! put the line of its primID after the source, as every other message has it.
  std::string withLineNumber(const std::string& message) const {
    for (const PrimitiveOrigin& o : origins_) {
      const std::string prefix =
          source_ + ": primitive " + std::to_string(o.id) + " (start heading " + std::to_string(o.startHeading) + "):";
      if (message.starts_with(prefix)) return source_ + ":" + std::to_string(o.line) + message.substr(source_.size());
    }
    return message;
  }

  const std::string& source_;
  std::vector<Line> lines_;  // non-blank lines only
  std::size_t next_ = 0;
  int lastLineNumber_ = 0;
  std::string context_;  // "primitive 3 (start heading 0)" while inside one
  int lastPoseCount_ = 0;
  std::map<std::pair<int, int>, int> firstLineOf_;  // (start heading, id) -> line
  std::vector<PrimitiveOrigin> origins_;
};

//! SBPL writes the end bin as start + turn with the remainder taken toward zero: a right turn
//! from heading 0 is -1, a left turn from 15 (of 16) is 0. The turn is read off the last pose's
//! unwrapped yaw, so the written bin matches SBPL's own files.
int sbplEndBin(const MotionPrimitive& p, const HeadingSet& headings) {
  const int n = headings.count();
  if (p.poses.empty() || !std::isfinite(p.poses.back().theta)) return p.endHeading;
  const double turns = std::round((p.poses.back().theta - headings.angle(p.endHeading)) / core::kTwoPi);
  if (std::fabs(turns) > 1000) return p.endHeading;
  const long long bin = p.endHeading + static_cast<long long>(turns) * n;
  return static_cast<int>(bin < 0 ? -((-bin) % n) : bin % n);
}

}  // namespace

core::Expected<MotionPrimitiveSet> parseMprim(std::string_view text, const std::string& sourceName) {
  try {
    MprimParser parser(text, sourceName);
    return parser.parse();
  } catch (const ParseFailure& failure) {
    return core::makeError(failure.message);
  } catch (const std::exception& e) {  // e.g. bad_alloc: never let a library exception escape
    return core::makeError(sourceName + ": " + e.what());
  }
}

core::Expected<MotionPrimitiveSetPtr> readMprimFile(const std::string& path) {
  core::Expected<std::string> text = core::readFile(path);
  if (!text) return text.error();
  core::Expected<MotionPrimitiveSet> set = parseMprim(*text, path);
  if (!set) return set.error();
  return std::make_shared<const MotionPrimitiveSet>(std::move(set).value());
}

std::string formatMprim(const MotionPrimitiveSet& set) {
  const HeadingSet& headings = set.headings();
  const bool nonUniformVariant = set.minTurningRadius_m.has_value() || !headings.isUniform();
  std::string out;
  out.reserve(64 + set.size() * 400);
  out += "resolution_m: " + fixed(set.resolution(), 6) + "\n";
  if (nonUniformVariant) out += "min_turning_radius_m: " + fixed(set.minTurningRadius_m.value_or(0.0), 6) + "\n";
  out += "numberofangles: " + std::to_string(headings.count()) + "\n";
  if (nonUniformVariant)
    for (int i = 0; i < headings.count(); ++i)
      out += "angle:" + std::to_string(i) + " " + fixed(headings.angle(i), 8) + "\n";
  out += "totalnumberofprimitives: " + std::to_string(set.size()) + "\n";
  for (const MotionPrimitive& p : set.all()) {
    out += "primID: " + std::to_string(p.id) + "\n";
    out += "startangle_c: " + std::to_string(p.startHeading) + "\n";
    out += "endpose_c: " + std::to_string(p.dx) + " " + std::to_string(p.dy) + " " +
           std::to_string(sbplEndBin(p, headings)) + "\n";
    out += "additionalactioncostmult: " + shortest(p.costMultiplier) + "\n";
    if (nonUniformVariant) out += "turning_radius: " + fixed(p.turningRadius_m, 4) + "\n";
    out += "intermediateposes: " + std::to_string(p.poses.size()) + "\n";
    for (const core::Pose2& q : p.poses) out += fixed(q.x, 4) + " " + fixed(q.y, 4) + " " + fixed(q.theta, 4) + "\n";
  }
  return out;
}

core::Status writeMprimFile(const MotionPrimitiveSet& set, const std::string& path) {
  const core::Status valid = set.validate();
  if (!valid) return core::makeError("not writing '" + path + "': " + valid.error().message);
  return core::writeFileAtomic(path, formatMprim(set));
}

}  // namespace latnav::primitives
