// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
#include "src/driver/core_identification.h"

#include <sstream>

namespace fdm {
namespace {

std::string Hex8(uint32_t v) {
  std::ostringstream s;
  s << "0x" << std::hex;
  s.width(8);
  s.fill('0');
  s << v;
  return s.str();
}

std::string Words(const CoreIdentification& c) {
  return "core_id " + Hex8(c.id_word) + ", core_max_size " + Hex8(c.max_size_word);
}

}  // namespace

CoreIdentification DecodeCoreIdentification(const UpdateStats& stats) {
  CoreIdentification c;
  c.id_word = stats.core_id;
  c.max_size_word = stats.core_max_size;
  c.present = (c.id_word >> 24) == kCoreIdMagic;
  if (!c.present) return c;
  c.version = (c.id_word >> 16) & 0xFFu;
  c.scan_pipelines = static_cast<int>((c.id_word >> 8) & 0xFFu);
  c.datapaths = c.id_word & 0xFFu;
  c.max_width = static_cast<int>(c.max_size_word >> 16);
  c.max_height = static_cast<int>(c.max_size_word & 0xFFFFu);
  return c;
}

std::string DatapathsText(uint32_t mask) {
  const bool f = (mask & DatapathBit(Datapath::kFloat)) != 0;
  const bool x = (mask & DatapathBit(Datapath::kFixed)) != 0;
  if (f && x) return "float and fixed";
  if (f) return "float";
  if (x) return "fixed";
  return "none";
}

std::string CoreIdentification::Describe() const {
  std::ostringstream s;
  if (id_word == 0 && max_size_word == 0) {
    s << "no identification (" << Words(*this)
      << ": a core built before the identification words, or not map_update_top)";
    return s.str();
  }
  if (!present) {
    s << "unrecognised identification (" << Words(*this) << ": magic 0x" << std::hex
      << (id_word >> 24) << ", expected 0x" << kCoreIdMagic << ")";
    return s.str();
  }
  s << DatapathsText(datapaths) << " datapath" << ((datapaths & (datapaths - 1)) ? "s" : "")
    << ", max " << max_width << "x" << max_height << ", " << scan_pipelines << " scan pipeline"
    << (scan_pipelines == 1 ? "" : "s") << " (" << Words(*this) << ")";
  return s.str();
}

std::string CoreMismatch(const CoreIdentification& core, const CoreExpectation& expected) {
  std::ostringstream s;
  if (!core.present) {
    s << "the core has " << core.Describe()
      << "; its datapath and maximum image size cannot be checked, so it is not used: rebuild "
         "the bitstream from this source (hw/hls/run_hls.tcl)";
    return s.str();
  }
  if (core.version != kCoreIdVersion) {
    s << "the core's identification is layout version " << core.version << ", this driver reads "
      << kCoreIdVersion << " (" << core.Describe() << ")";
    return s.str();
  }
  if ((core.datapaths & ~kAllDatapaths) != 0 || (core.datapaths & kAllDatapaths) == 0) {
    s << "the core names an unknown datapath mask 0x" << std::hex << core.datapaths << std::dec
      << " (" << core.Describe() << ")";
    return s.str();
  }
  if (expected.datapath && !core.Computes(*expected.datapath)) {
    s << "the core was built with the " << DatapathsText(core.datapaths)
      << " datapath, but the " << DatapathName(*expected.datapath)
      << " datapath was asked for (~datapath / --datapath); load the bitstream built with "
      << (*expected.datapath == Datapath::kFixed ? "DATAPATH=fixed" : "DATAPATH=float")
      << " or ask for " << DatapathsText(core.datapaths) << " (" << core.Describe() << ")";
    return s.str();
  }
  if (core.max_width != expected.max_width || core.max_height != expected.max_height) {
    s << "the core was built for images of at most " << core.max_width << "x" << core.max_height
      << ", this driver for " << expected.max_width << "x" << expected.max_height
      << " (FDM_MAX_WIDTH x FDM_MAX_HEIGHT; hw/hls/run_hls.tcl MAX_SIZE): build both with the "
         "same maximum ("
      << core.Describe() << ")";
    return s.str();
  }
  return std::string();
}

}  // namespace fdm
