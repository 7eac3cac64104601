# Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
#
# Vivado block design of the map-update accelerator on the ZC706 (Zynq-7045,
# xc7z045ffg900-2): PS7, the HLS IP map_update_top (hw/hls/run_hls.tcl with
# EXPORT=1), one HP port per m_axi bundle, GP0 for the AXI-Lite control
# block and the reset GPIO, the ap_done interrupt on IRQ_F2P[0].
#
# NOT RUN HERE: this repository's environment has no Vivado. Written for
# Vivado 2022.2 and Vitis HLS 2022.2 (processing_system7 5.5, axi_gpio 2.0,
# smartconnect 1.0, axi_interconnect 2.1, proc_sys_reset 5.0,
# util_vector_logic 2.0, xlconcat 2.1; ZC706 board files rev 1.4). Other
# versions may need other IP revisions (`get_ipdefs` lists them).
#
#   vitis_hls -f hw/hls/run_hls.tcl           (with EXPORT=1: the IP catalog)
#   vivado -mode batch -source hw/vivado/zc706_block_design.tcl
#   Switches (environment): IP_REPO [fdm_map_update/solution1/impl/ip]
#                           PROJECT_DIR [fdm_zc706]   BUILD [0]: 1 = bitstream + .xsa
#                           FCLK_MHZ [100] (125 meets timing in the paper, alone)
#
# Address map (must match hw/dts/fpga-depth-mapper.dtso and the driver's
# defaults; test/driver/hw_collateral_test.cpp checks the two agree):
#   map_update_top s_axi_control   0x43C00000, 64K   (UIO fdm_map_update)
#   axi_gpio (reset of the core)   0x41200000, 64K   (UIO fdm_map_update_reset)
#   IRQ_F2P[0] = GIC SPI 29 (ID 61), level high       (interrupts = <0 29 4>)
# m_axi bundles -> HP ports (each 64-bit, its own 0.8 GB/s at 100 MHz; the
# cycle simulation assumes exactly this, hw/README.md "Cycle simulation"):
#   m_axi_gmem_map_in  -> S_AXI_HP0    map points in
#   m_axi_gmem_map_out -> S_AXI_HP1    map points out
#   m_axi_gmem_image   -> S_AXI_HP2    keyframe image, frame cache load
#   m_axi_gmem_param   -> S_AXI_HP3    parameter block, stats
# The HP ports are not cache coherent: the driver syncs the u-dma-buf.

proc env_or {name default} {
  if {[info exists ::env($name)]} { return $::env($name) }
  return $default
}

set root [file normalize [file join [file dirname [info script]] .. ..]]
set ip_repo [env_or IP_REPO [file join [pwd] fdm_map_update solution1 impl ip]]
set project_dir [env_or PROJECT_DIR fdm_zc706]
set build [env_or BUILD 0]
set fclk_mhz [env_or FCLK_MHZ 100]

set ctrl_base 0x43C00000
set gpio_base 0x41200000
set range_64k 64K

create_project -force fdm_zc706 $project_dir -part xc7z045ffg900-2
set_property board_part xilinx.com:zc706:part0:1.4 [current_project]
set_property ip_repo_paths [list $ip_repo] [current_project]
update_ip_catalog

create_bd_design fdm
# --- Processing system: ZC706 preset, FCLK0, GP0 master, four HP slaves, IRQ_F2P.
set ps [create_bd_cell -type ip -vlnv xilinx.com:ip:processing_system7:5.5 ps7]
apply_bd_automation -rule xilinx.com:bd_rule:processing_system7 \
    -config {make_external "FIXED_IO, DDR" apply_board_preset "1" Master "Disable" Slave "Disable"} $ps
set_property -dict [list \
    CONFIG.PCW_FPGA0_PERIPHERAL_FREQMHZ $fclk_mhz \
    CONFIG.PCW_USE_M_AXI_GP0 {1} \
    CONFIG.PCW_USE_S_AXI_HP0 {1} CONFIG.PCW_S_AXI_HP0_DATA_WIDTH {64} \
    CONFIG.PCW_USE_S_AXI_HP1 {1} CONFIG.PCW_S_AXI_HP1_DATA_WIDTH {64} \
    CONFIG.PCW_USE_S_AXI_HP2 {1} CONFIG.PCW_S_AXI_HP2_DATA_WIDTH {64} \
    CONFIG.PCW_USE_S_AXI_HP3 {1} CONFIG.PCW_S_AXI_HP3_DATA_WIDTH {64} \
    CONFIG.PCW_USE_FABRIC_INTERRUPT {1} CONFIG.PCW_IRQ_F2P_INTR {1} \
    CONFIG.PCW_IRQ_F2P_MODE {DIRECT} \
] $ps

# --- The accelerator.
set fdm [create_bd_cell -type ip -vlnv fpga_depth_mapper:hls:map_update_top:1.0 map_update_top_0]

# --- Reset GPIO: output 0 drives the core's ap_rst_n (ANDed with the system
# reset), default 1 so the core runs out of reset.
set gpio [create_bd_cell -type ip -vlnv xilinx.com:ip:axi_gpio:2.0 fdm_reset_gpio]
set_property -dict [list CONFIG.C_GPIO_WIDTH {1} CONFIG.C_ALL_OUTPUTS {1} \
    CONFIG.C_DOUT_DEFAULT {0x00000001}] $gpio
set rst_and [create_bd_cell -type ip -vlnv xilinx.com:ip:util_vector_logic:2.0 fdm_reset_and]
set_property -dict [list CONFIG.C_SIZE {1} CONFIG.C_OPERATION {and}] $rst_and
set sys_rst [create_bd_cell -type ip -vlnv xilinx.com:ip:proc_sys_reset:5.0 sys_reset]

# --- Clock and reset.
set clk [get_bd_pins ps7/FCLK_CLK0]
connect_bd_net [get_bd_pins ps7/FCLK_RESET0_N] [get_bd_pins sys_reset/ext_reset_in]
connect_bd_net $clk [get_bd_pins sys_reset/slowest_sync_clk] \
    [get_bd_pins ps7/M_AXI_GP0_ACLK] \
    [get_bd_pins ps7/S_AXI_HP0_ACLK] [get_bd_pins ps7/S_AXI_HP1_ACLK] \
    [get_bd_pins ps7/S_AXI_HP2_ACLK] [get_bd_pins ps7/S_AXI_HP3_ACLK] \
    [get_bd_pins map_update_top_0/ap_clk] [get_bd_pins fdm_reset_gpio/s_axi_aclk]
connect_bd_net [get_bd_pins sys_reset/peripheral_aresetn] [get_bd_pins fdm_reset_and/Op1] \
    [get_bd_pins fdm_reset_gpio/s_axi_aresetn]
connect_bd_net [get_bd_pins fdm_reset_gpio/gpio_io_o] [get_bd_pins fdm_reset_and/Op2]
connect_bd_net [get_bd_pins fdm_reset_and/Res] [get_bd_pins map_update_top_0/ap_rst_n]

# --- GP0 -> AXI-Lite: the control block and the GPIO.
set ic [create_bd_cell -type ip -vlnv xilinx.com:ip:axi_interconnect:2.1 gp0_interconnect]
set_property CONFIG.NUM_MI {2} $ic
connect_bd_intf_net [get_bd_intf_pins ps7/M_AXI_GP0] [get_bd_intf_pins gp0_interconnect/S00_AXI]
connect_bd_intf_net [get_bd_intf_pins gp0_interconnect/M00_AXI] \
    [get_bd_intf_pins map_update_top_0/s_axi_control]
connect_bd_intf_net [get_bd_intf_pins gp0_interconnect/M01_AXI] \
    [get_bd_intf_pins fdm_reset_gpio/S_AXI]
connect_bd_net $clk [get_bd_pins gp0_interconnect/ACLK] [get_bd_pins gp0_interconnect/S00_ACLK] \
    [get_bd_pins gp0_interconnect/M00_ACLK] [get_bd_pins gp0_interconnect/M01_ACLK]
connect_bd_net [get_bd_pins sys_reset/interconnect_aresetn] [get_bd_pins gp0_interconnect/ARESETN]
connect_bd_net [get_bd_pins sys_reset/peripheral_aresetn] \
    [get_bd_pins gp0_interconnect/S00_ARESETN] [get_bd_pins gp0_interconnect/M00_ARESETN] \
    [get_bd_pins gp0_interconnect/M01_ARESETN]

# --- One HP port per m_axi bundle (a SmartConnect each converts the HLS
# port's 64-bit AXI4 to the HP port's AXI3).
set hp_of_bundle {gmem_map_in S_AXI_HP0 gmem_map_out S_AXI_HP1 gmem_image S_AXI_HP2 gmem_param S_AXI_HP3}
foreach {bundle hp} $hp_of_bundle {
  set sc [create_bd_cell -type ip -vlnv xilinx.com:ip:smartconnect:1.0 sc_$bundle]
  set_property -dict [list CONFIG.NUM_SI {1} CONFIG.NUM_MI {1}] $sc
  connect_bd_intf_net [get_bd_intf_pins map_update_top_0/m_axi_$bundle] [get_bd_intf_pins sc_$bundle/S00_AXI]
  connect_bd_intf_net [get_bd_intf_pins sc_$bundle/M00_AXI] [get_bd_intf_pins ps7/$hp]
  connect_bd_net $clk [get_bd_pins sc_$bundle/aclk]
  # The core's reset (system reset AND the GPIO) resets its SmartConnects
  # too: a core reset in the middle of a burst leaves no half transaction in
  # the interconnect to hang the HP port.
  connect_bd_net [get_bd_pins fdm_reset_and/Res] [get_bd_pins sc_$bundle/aresetn]
}

# --- Interrupt: ap_done (the core's `interrupt` pin) -> IRQ_F2P[0] (SPI 29).
set irq [create_bd_cell -type ip -vlnv xilinx.com:ip:xlconcat:2.1 irq_concat]
set_property CONFIG.NUM_PORTS {1} $irq
connect_bd_net [get_bd_pins map_update_top_0/interrupt] [get_bd_pins irq_concat/In0]
connect_bd_net [get_bd_pins irq_concat/dout] [get_bd_pins ps7/IRQ_F2P]

# --- Address map.
assign_bd_address -offset $ctrl_base -range $range_64k -target_address_space [get_bd_addr_spaces ps7/Data] \
    [get_bd_addr_segs map_update_top_0/s_axi_control/Reg] -force
assign_bd_address -offset $gpio_base -range $range_64k -target_address_space [get_bd_addr_spaces ps7/Data] \
    [get_bd_addr_segs fdm_reset_gpio/S_AXI/Reg] -force
# Each bundle sees the whole DDR (1 GiB on the ZC706) through its HP port.
foreach {bundle hp} $hp_of_bundle {
  assign_bd_address -offset 0x00000000 -range 1G \
      -target_address_space [get_bd_addr_spaces map_update_top_0/Data_m_axi_$bundle] \
      [get_bd_addr_segs ps7/${hp}/HP[string index $hp end]_DDR_LOWOCM] -force
}

validate_bd_design
save_bd_design
set wrapper [make_wrapper -files [get_files fdm.bd] -top]
add_files -norecurse $wrapper
set_property top fdm_wrapper [current_fileset]

if {$build} {
  launch_runs impl_1 -to_step write_bitstream -jobs 4
  wait_on_run impl_1
  write_hw_platform -fixed -include_bit -force -file [file join $project_dir fdm_zc706.xsa]
}
