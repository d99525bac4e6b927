#pragma once
//! Label images from a semantic segmenter, and the table that maps the segmenter's labels to
//! latnav's terrain classes (the binary terrain features of ../shared/DESIGN.md, "Feature maps").
//! A LabelImage holds one segmenter label id per pixel; it is read from a class-id PNG (8- or
//! 16-bit, one channel) or decoded from a colour PNG through a ColourTable (RUGD's
//! `id name R G B` colour map). A TerrainClassTable (YAML) then says which segmenter labels vote
//! for which terrain class (asphalt, gravel, dirt -> road; grass -> grass; ...); GroundProjection
//! uses it to turn label images into terrain maps.
//!
//!   auto colours = readColourTable("RUGD_annotation-colormap.txt").value();
//!   auto image = readColourLabelImage("creek_00001.png", colours).value();  // image.unknownPixels
//!   auto classes = readTerrainClassTable("profiles/rugd_terrain.yaml", &colours).value();
//!
//! A terrain class table (YAML; every key is checked, unknown keys are errors):
//!
//!   classes:                  # required, in class-index order: index 0 is the first entry
//!     - name: road            # a latnav terrain feature (a layer name), unique
//!       labels: [asphalt, gravel, dirt, concrete]  # segmenter label names (from the colour
//!     - name: grass                                # table) or ids; each label in one class only
//!       labels: [grass, 13]
//!   ignore: [void, sky]       # optional: labels that vote for no class
//!   unlisted: error           # optional, error (default) | ignore: what to do with labels in
//!                             # neither `classes` nor `ignore`: colour-table labels (checked when
//!                             # the table is read) and ids found in the images (checked by
//!                             # `latnav features build`; with `ignore` they are a warning)
#include <cstddef>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "latnav/core/Expected.hpp"

namespace latnav::perception {

//! One segmenter label id per pixel; row-major, row 0 is the top of the image, column 0 its left.
struct LabelImage {
  //! The id of a pixel that has no label (an unknown colour, or a pixel no segmenter labelled).
  static constexpr std::uint16_t kUnlabelled = 0xFFFF;

  int width = 0;                   //!< [px]
  int height = 0;                  //!< [px]
  std::vector<std::uint16_t> ids;  //!< width * height label ids

  LabelImage() = default;
  LabelImage(int widthPx, int heightPx, std::uint16_t fill = kUnlabelled)
      : width(widthPx),
        height(heightPx),
        ids(static_cast<std::size_t>(widthPx) * static_cast<std::size_t>(heightPx), fill) {}

  std::uint16_t& operator()(int u, int v) {
    return ids[static_cast<std::size_t>(v) * static_cast<std::size_t>(width) + static_cast<std::size_t>(u)];
  }
  std::uint16_t operator()(int u, int v) const {
    return ids[static_cast<std::size_t>(v) * static_cast<std::size_t>(width) + static_cast<std::size_t>(u)];
  }
};

//! A segmenter label and its colour in colour-coded label images.
struct ColourLabel {
  std::uint16_t id = 0;  //!< < LabelImage::kUnlabelled
  std::string name;      //!< unique in its table, without white space
  std::uint8_t red = 0, green = 0, blue = 0;
};

//! A segmenter's labels with their colours (RUGD_annotation-colormap.txt and the like). Ids and
//! colours are unique.
struct ColourTable {
  std::vector<ColourLabel> labels;

  //! nullptr when there is no such label.
  const ColourLabel* findName(const std::string& name) const;
  const ColourLabel* findId(std::uint16_t id) const;
};

//! Parses `id name R G B` lines (RUGD's colour map format): id in [0, 65534], R G B in [0, 255];
//! blank lines and lines starting with '#' are skipped. `source` names the text in errors, which
//! give the line, what was expected and what was found (also for duplicate ids and colours).
core::Expected<ColourTable> parseColourTable(const std::string& text, const std::string& source);
core::Expected<ColourTable> readColourTable(const std::string& path);

//! A decoded label image and what could not be decoded.
struct LabelImageRead {
  LabelImage image;
  std::size_t unknownPixels = 0;   //!< pixels whose colour is in no table entry (now kUnlabelled)
  std::size_t unknownColours = 0;  //!< distinct such colours
};

//! A class-id image: an 8- or 16-bit single-channel PNG (or any format OpenCV reads losslessly),
//! pixel value = label id. A 16-bit value of 65535 reads as kUnlabelled. A colour image is an
//! error that says to give a colour table.
core::Expected<LabelImageRead> readClassIdImage(const std::string& path);

//! Writes a class-id image readClassIdImage reads back to the same ids: a 16-bit single-channel
//! PNG (kUnlabelled as 65535), written atomically. Errors name the file.
core::Status writeClassIdImage(const LabelImage& image, const std::string& path);

//! A colour-coded label image (8-bit RGB or RGBA, alpha ignored) decoded through `colours` by
//! exact RGB match; colours in no entry become kUnlabelled and are counted.
core::Expected<LabelImageRead> readColourLabelImage(const std::string& path, const ColourTable& colours);

//! Decodes interleaved 8-bit R, G, B pixels (`channels` 3 or 4 bytes per pixel, R first; rows
//! `rowStride` bytes apart) through `colours`, as readColourLabelImage does.
LabelImageRead decodeColourLabels(const std::uint8_t* pixels, int width, int height, int channels,
                                  std::size_t rowStride, const ColourTable& colours);

//! Maps segmenter label ids to terrain class indices [0, classCount()), or kNoClass for labels
//! that vote for nothing (ignored, unlisted or kUnlabelled). Copyable value; lookups are one
//! table read (65536 entries), so the per-pixel hot loop has no branches or searches.
class TerrainClassTable {
 public:
  static constexpr std::uint8_t kNoClass = 0xFF;
  //! Class indices fit in 8 bits, one value being kNoClass.
  static constexpr int kMaxClasses = 254;

  TerrainClassTable();

  //! Classes `names` (index = position) with `idToClass` pairs (segmenter id, class index).
  //! Errors: empty or duplicate names, too many classes, a class index out of range, an id
  //! mapped twice or kUnlabelled.
  //! `ignored` ids vote for nothing but are listed (see listed()).
  static core::Expected<TerrainClassTable> create(std::vector<std::string> names,
                                                  const std::vector<std::pair<std::uint16_t, int>>& idToClass,
                                                  const std::vector<std::uint16_t>& ignored = {});
  //! Segmenter id i votes for class i, for i < names.size().
  static core::Expected<TerrainClassTable> identity(std::vector<std::string> names);

  int classCount() const { return static_cast<int>(names_.size()); }
  const std::vector<std::string>& classNames() const { return names_; }
  //! Index of a class name, or -1.
  int classIndex(const std::string& name) const;
  std::uint8_t classOf(std::uint16_t id) const { return lookup_[id]; }
  //! The whole table: 65536 entries indexed by segmenter id.
  const std::uint8_t* lookup() const { return lookup_.data(); }
  //! Whether the table names the id: in a class or ignored. kUnlabelled counts as listed (it is
  //! no segmenter's label).
  bool listed(std::uint16_t id) const { return lookup_[id] != kNoClass || id == LabelImage::kUnlabelled || ignored_[id]; }
  //! The table's `unlisted: ignore` (labels in neither classes nor ignore are dropped with a
  //! warning); false: they are an error (the default).
  bool unlistedIgnored() const { return unlistedIgnored_; }
  void setUnlistedIgnored(bool ignored) { unlistedIgnored_ = ignored; }
  //! The file the table was read from ("" when made in code), for messages.
  const std::string& source() const { return source_; }
  void setSource(std::string source) { source_ = std::move(source); }

 private:
  std::vector<std::string> names_;
  std::vector<std::uint8_t> lookup_;
  std::vector<bool> ignored_;  //!< 65536 entries: the ids of `ignore`
  bool unlistedIgnored_ = false;
  std::string source_;
};

//! Parses a terrain class table (format above). Label names are resolved through `vocabulary`
//! (may be nullptr: then labels must be ids and `unlisted` is checked against the images'
//! ids, by whoever projects them: latnav features build). Errors name the
//! source, line, key path, the expected and the actual value.
core::Expected<TerrainClassTable> parseTerrainClassTable(const std::string& yamlText, const std::string& source,
                                                         const ColourTable* vocabulary);
core::Expected<TerrainClassTable> readTerrainClassTable(const std::string& path, const ColourTable* vocabulary);

//! The table as YAML (the format above, labels as ids) that parseTerrainClassTable reads back to
//! the same classes, ids, ignored ids and `unlisted`; `comment` (may be empty) goes first as '#' lines.
std::string formatTerrainClassTable(const TerrainClassTable& table, const std::string& comment = "");

}  // namespace latnav::perception
