#pragma once
//! DemonstrationStore: demonstrations on disk, crash-safe. One file per demonstration,
//! `NNNNNN-<name>.demo` in the store's folder, written to a temporary name, fsync'd, renamed and
//! the folder fsync'd (core::writeFileAtomic), so a crash loses at most the demonstration being
//! written. Each file carries a CRC-32 and the length of its body; on loading, a file whose
//! header, length or checksum does not match (a torn or corrupted write, a disk error) is
//! skipped with a warning naming it, and every other demonstration loads.
//!
//! File format (text, version 1):
//!   latnav-demonstration 1
//!   name: <name>                 # free text without a newline
//!   site: <site folder>          # where its feature maps are (may be empty)
//!   time: <seconds>              # when it was recorded (the operator's clock)
//!   bytes: <length of the body>
//!   crc32: <CRC-32 of the body, 8 hex digits>
//!   ---
//!   <the trajectory as CSV: t,x,y,theta>
//!
//!   DemonstrationStore store = DemonstrationStore::open("demos").value();
//!   store.add({"zone pass 1", "sites/b", 12.5, trajectory});
//!   for (const auto& d : store.records()) ...
#include <string>
#include <vector>

#include "latnav/core/Expected.hpp"
#include "latnav/core/Trajectory.hpp"

namespace latnav::learn {

struct StoredDemonstration {
  std::string name;
  std::string site;
  double time = 0.0;
  core::Trajectory trajectory;
  std::string file;  //!< set when loaded or added
};

class DemonstrationStore {
 public:
  //! Opens (creating it when missing) the folder and loads every demonstration in it, oldest
  //! first. Damaged files are skipped and listed in warnings().
  static core::Expected<DemonstrationStore> open(const std::string& folder);

  //! Writes one more demonstration crash-safely and keeps it in records(). Errors: an empty
  //! trajectory, a name with a newline, a failed write (nothing is then kept).
  core::Status add(StoredDemonstration demo);

  const std::vector<StoredDemonstration>& records() const { return records_; }
  const std::vector<std::string>& warnings() const { return warnings_; }
  const std::string& folder() const { return folder_; }

  //! The file's text for a demonstration (what add writes), and its parser (for tests and tools).
  static std::string encode(const StoredDemonstration& demo);
  static core::Expected<StoredDemonstration> decode(const std::string& text, const std::string& file);

 private:
  std::string folder_;
  std::vector<StoredDemonstration> records_;
  std::vector<std::string> warnings_;
  unsigned next_ = 1;
};

}  // namespace latnav::learn
