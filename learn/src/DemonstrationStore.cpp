#include "latnav/learn/DemonstrationStore.hpp"

#include <zlib.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iomanip>
#include <sstream>

#include "latnav/core/AtomicFile.hpp"
#include "latnav/core/Log.hpp"

namespace latnav::learn {

namespace fs = std::filesystem;

namespace {

constexpr const char* kMagic = "latnav-demonstration 1";

std::uint32_t crc(const std::string& s) {
  return static_cast<std::uint32_t>(
      ::crc32(0L, reinterpret_cast<const Bytef*>(s.data()), static_cast<uInt>(s.size())));
}

std::string trajectoryCsv(const core::Trajectory& t) {
  std::ostringstream out;
  out << "t,x,y,theta\n" << std::setprecision(17);
  for (std::size_t i = 0; i < t.poses.size(); ++i)
    out << (i < t.times.size() ? t.times[i] : static_cast<double>(i)) << "," << t.poses[i].x << "," << t.poses[i].y
        << "," << t.poses[i].theta << "\n";
  return out.str();
}

std::string safeName(const std::string& name) {
  std::string s;
  for (char c : name) s += (std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '_') ? c : '_';
  if (s.size() > 40) s.resize(40);
  return s.empty() ? "demo" : s;
}

}  // namespace

std::string DemonstrationStore::encode(const StoredDemonstration& demo) {
  const std::string body = trajectoryCsv(demo.trajectory);
  std::ostringstream out;
  char hex[9];
  std::snprintf(hex, sizeof hex, "%08x", crc(body));
  out << kMagic << "\nname: " << demo.name << "\nsite: " << demo.site << "\ntime: " << std::setprecision(17)
      << demo.time << "\nbytes: " << body.size() << "\ncrc32: " << hex << "\n---\n"
      << body;
  return out.str();
}

core::Expected<StoredDemonstration> DemonstrationStore::decode(const std::string& text, const std::string& file) {
  std::istringstream in(text);
  std::string line;
  auto bad = [&](const std::string& what) { return core::makeError(file + ": " + what); };
  if (!std::getline(in, line) || line != kMagic) return bad("not a latnav demonstration (expected '" + std::string(kMagic) + "' on line 1)");
  StoredDemonstration d;
  d.file = file;
  std::size_t bytes = 0;
  std::string crcText;
  const char* keys[] = {"name: ", "site: ", "time: ", "bytes: ", "crc32: "};
  for (int k = 0; k < 5; ++k) {
    if (!std::getline(in, line) || line.rfind(keys[k], 0) != 0)
      return bad("line " + std::to_string(k + 2) + ": expected '" + std::string(keys[k]) + "...' (a torn header?)");
    const std::string v = line.substr(std::string(keys[k]).size());
    const std::string at = "line " + std::to_string(k + 2) + ": ";
    if (k == 0) d.name = v;
    if (k == 1) d.site = v;
    // The whole value must be the number (std::stod took "nan", "inf" and "12abc").
    if (k == 2) {
      const auto [end, ec] = std::from_chars(v.data(), v.data() + v.size(), d.time);
      if (v.empty() || ec != std::errc() || end != v.data() + v.size() || !std::isfinite(d.time))
        return bad(at + "time: expected a finite number of seconds, got '" + v + "'");
    }
    if (k == 3) {
      const auto [end, ec] = std::from_chars(v.data(), v.data() + v.size(), bytes);
      if (v.empty() || ec != std::errc() || end != v.data() + v.size())
        return bad(at + "bytes: expected the body's length, a whole number >= 0, got '" + v + "'");
    }
    if (k == 4) crcText = v;
  }
  if (!std::getline(in, line) || line != "---") return bad("line 7: expected '---'");
  const std::size_t bodyStart = static_cast<std::size_t>(in.tellg());
  const std::string body = text.substr(std::min(bodyStart, text.size()));
  if (body.size() != bytes)
    return bad("the body has " + std::to_string(body.size()) + " bytes, the header says " + std::to_string(bytes) +
               " (a torn write)");
  char hex[9];
  std::snprintf(hex, sizeof hex, "%08x", crc(body));
  if (crcText != hex) return bad("checksum mismatch (header " + crcText + ", body " + hex + "): a corrupted file");
  auto t = core::parseTrajectoryCsv(body, file);
  if (!t) return t.error();
  d.trajectory = std::move(*t);
  return d;
}

core::Expected<DemonstrationStore> DemonstrationStore::open(const std::string& folder) {
  std::error_code ec;
  fs::create_directories(folder, ec);
  if (ec) return core::makeError(folder + ": cannot create the demonstration store: " + ec.message());
  DemonstrationStore store;
  store.folder_ = folder;
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(folder, ec))
    if (e.is_regular_file() && e.path().extension() == ".demo" && e.path().filename().string()[0] != '.')
      files.push_back(e.path());
  if (ec) return core::makeError(folder + ": cannot list the demonstration store: " + ec.message());
  std::sort(files.begin(), files.end());
  for (const auto& f : files) {
    const std::string stem = f.filename().string();
    try {
      store.next_ = std::max(store.next_, static_cast<unsigned>(std::stoul(stem.substr(0, 6))) + 1);
    } catch (const std::exception&) {
    }
    auto text = core::readFile(f.string());
    if (!text) {
      store.warnings_.push_back(text.error().message + "; skipped");
      continue;
    }
    auto d = decode(*text, f.string());
    if (!d) {
      store.warnings_.push_back(d.error().message + "; skipped");
      core::logWarn(store.warnings_.back());
      continue;
    }
    store.records_.push_back(std::move(*d));
  }
  return store;
}

core::Status DemonstrationStore::add(StoredDemonstration demo) {
  if (demo.trajectory.poses.empty()) return core::makeError("demonstration " + demo.name + ": no poses (an empty demonstration)");
  if (demo.name.find('\n') != std::string::npos || demo.site.find('\n') != std::string::npos)
    return core::makeError("demonstration " + demo.name + ": names and sites cannot contain a newline");
  // A file decode() would refuse (time: nan) is not written.
  if (!std::isfinite(demo.time))
    return core::makeError("demonstration " + demo.name + ": time: expected a finite number of seconds, got " +
                           std::to_string(demo.time));
  char number[8];
  std::snprintf(number, sizeof number, "%06u", next_);
  const std::string file = (fs::path(folder_) / (std::string(number) + "-" + safeName(demo.name) + ".demo")).string();
  if (auto s = core::writeFileAtomic(file, encode(demo)); !s) return s;
  ++next_;
  demo.file = file;
  records_.push_back(std::move(demo));
  return core::Ok{};
}

}  // namespace latnav::learn
