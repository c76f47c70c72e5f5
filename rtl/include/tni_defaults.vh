// SPDX-License-Identifier: MIT
// Default pipeline depths, memory-port order and ray dealing, the one definition: every
// module whose parameters default to them (tni_top, tni_sys, tni_trv and its step
// modules, tni_ist, the box and triangle units, the T&I bench) includes this file
// ahead of its header, and tb/tni/host.py reads the numbers from here.  The depths
// were chosen with make timing for 500 MHz on Nangate45 typical; measured, the box units reach 522-531 MHz and the IST
// datapaths 499 (MT) and 494 MHz (WT) at these depths; MT at 31 and 32 stages was
// no faster (README "Area and timing on a real library").
`ifndef TNI_DEFAULTS_VH
`define TNI_DEFAULTS_VH
`define TNI_BOX_STAGES 7
`define TNI_IST_STAGES_MT 30
`define TNI_IST_STAGES_WT 33
// the IST depth of a triangle test (TRI_TEST 0 Moller-Trumbore, 1 watertight)
`define TNI_IST_STAGES(tri) ((tri) != 0 ? `TNI_IST_STAGES_WT : `TNI_IST_STAGES_MT)
// The unit's memory port (tni_top): line requests in flight, and the triangle L1s'
// requests granted first.  Chosen with make bench-balance (README "Balance"): the
// car's and the forest's 1280x720 frames run 1.00x-1.05x as fast as with round
// robin and 256 in flight (the fixed memory model; the car 1.01x on LPDDR3, where
// 16 in flight would lose 1%).
`define TNI_MEM_OUTST 32
`define TNI_MEM_IST_FIRST 1
// The unit's ray distributor (tni_top): rays dealt to a TRV in blocks of one 8x8
// tile of the ray generator's walk, and a TRV with SLOTS / RAY_SPILL_DIV free slots
// (32 of 128) takes a ray of a full TRV's block.  Chosen with bench/rtl_frame.py
// on the car at 1280x720 (README "Rays dealt to the TRVs in blocks").
`define TNI_RAY_BLOCK 64
`define TNI_RAY_SPILL_DIV 4
`endif
