// SPDX-License-Identifier: MIT
// The parameter list of every step module (tni_step_ports.vh has its ports).
    parameter EXP_W      = 8,    // exponent bits
    parameter MAN_W      = 23,   // fraction bits
    parameter SLOTS      = 32,   // rays in flight (power of two)
    parameter DIRECTED   = 1,    // box rounding: 1 directed, 0 RNE
    parameter BOX_ULPS   = 2,    // box interval widening in ulps
    parameter BOX_STAGES = `TNI_BOX_STAGES,    // ray-AABB pipeline stages
    parameter PACKED     = 0,    // storage of the node records: 0 full, 1 packed
    parameter QUANT      = 0     // two-BVH nodes: 0 boxes, k > 0 quantized to k-bit counts (packed)
