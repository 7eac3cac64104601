// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
//
// The reference implementation of the cycle simulation: the same bounded-
// FIFO dataflow network and max-plus recurrence as SimulateUpdate
// (cycle_simulation.h), written as one generic firing at a time (a virtual
// Peek / Pop per firing). SimulateUpdate computes the same firings with
// specialised loops; the equivalence test requires both to give identical
// results, field by field, on recorded and synthetic workloads. Not used by
// the backends.
#ifndef FPGA_DEPTH_MAPPER_CYCLE_SIMULATION_REFERENCE_H_
#define FPGA_DEPTH_MAPPER_CYCLE_SIMULATION_REFERENCE_H_

#include "fpga_depth_mapper/cycle_simulation.h"

namespace fdm {

/// SimulateUpdate's contract (cycle_simulation.h), the reference way.
CycleSimResult SimulateUpdateReference(const CycleSimConfig& config, const ScanWorkload& workload,
                                       const KernelDescription& kernel = DescribeKernel());

}  // namespace fdm

#endif  // FPGA_DEPTH_MAPPER_CYCLE_SIMULATION_REFERENCE_H_
