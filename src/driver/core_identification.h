// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
//
// Which build of map_update_top a bitstream is: the identification words
// every core writes into its UpdateStats block (hw/kernel/core_id.h:
// core_id at byte 28, core_max_size at byte 160), decoded, described and
// compared with what the driver expects. FpgaBackend reads them at open
// (an identification update, fpga_backend.h) and after every update.
//
// Identification words of 0 (a core built before they existed: they were
// reserved and zeroed) are refused like a mismatch: such a core's datapath
// and maximum size cannot be known, and assuming them would break the
// bit-exactness with the emulation without a word. Rebuild the bitstream.
#ifndef FPGA_DEPTH_MAPPER_SRC_DRIVER_CORE_IDENTIFICATION_H_
#define FPGA_DEPTH_MAPPER_SRC_DRIVER_CORE_IDENTIFICATION_H_

#include <cstdint>
#include <optional>
#include <string>

#include "hw/kernel/core_id.h"
#include "hw/kernel/datapath.h"
#include "hw/kernel/kernel_config.h"
#include "hw/kernel/update_stats.h"

namespace fdm {

struct CoreIdentification {
  uint32_t id_word = 0;        ///< UpdateStats::core_id as read
  uint32_t max_size_word = 0;  ///< UpdateStats::core_max_size as read
  bool present = false;        ///< id_word carries kCoreIdMagic
  uint32_t version = 0;
  uint32_t datapaths = 0;  ///< mask of DatapathBit()
  int scan_pipelines = 0;
  int max_width = 0;
  int max_height = 0;

  bool Computes(Datapath d) const { return (datapaths & DatapathBit(d)) != 0; }
  /// "float datapath, max 752x480, 1 scan pipeline (core_id 0xfd010101,
  /// core_max_size 0x02f001e0)", or what is wrong with the words.
  std::string Describe() const;
};

CoreIdentification DecodeCoreIdentification(const UpdateStats& stats);

/// "float", "fixed", "float and fixed", "none".
std::string DatapathsText(uint32_t mask);

/// What the driver needs of the core.
struct CoreExpectation {
  std::optional<Datapath> datapath;  ///< unset: any (each update is checked)
  int max_width = kMaxWidth;         ///< the driver's build (FDM_MAX_WIDTH)
  int max_height = kMaxHeight;
};

/// "" if the core can serve the driver; else why not, naming the core's
/// value and the expected one.
std::string CoreMismatch(const CoreIdentification& core, const CoreExpectation& expected);

}  // namespace fdm

#endif  // FPGA_DEPTH_MAPPER_SRC_DRIVER_CORE_IDENTIFICATION_H_
