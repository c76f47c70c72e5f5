// SPDX-License-Identifier: MIT
// The constants every step module derives from its parameters and its
// architecture: include first in the module body, after
// `define TNI_STEP_ARCH ARCH_<NAME>.
localparam W  = EXP_W + MAN_W + 1;
localparam SW = SLOTS > 1 ? $clog2(SLOTS) : 1;
`include "tni_layout.vh"
`include "tni_bus.vh"
localparam ST_W      = arch_st_w(`TNI_STEP_ARCH);
// (the format's width spelled out: yosys 0.23 does not evaluate this call with W in
// the ports' widths)
localparam NODE_BITS = arch_node_bits(`TNI_STEP_ARCH, PACKED, EXP_W + MAN_W + 1, QUANT);
`include "tni_bus_tok.vh"
`undef TNI_STEP_ARCH
