// SPDX-License-Identifier: MIT
/* verilator lint_off UNUSEDPARAM */
// Internal stream buses of the T&I unit: field offsets (LSB first), one place.
// Include inside a module after `localparam W = EXP_W + MAN_W + 1;`.
// A float field is W bits; vectors are x | y << W | z << 2W.

// ray, as the host hands it to the unit (FIFO#2)
localparam integer RB_ID    = 0;              // 32  ray id
localparam integer RB_ANY   = 32;             // 1   any-hit (shadow) ray
localparam integer RB_K     = 33;             // 6   watertight axes {kz, ky, kx}
localparam integer RB_ORG   = 39;             // 3W
localparam integer RB_DIR   = 39 + 3 * W;     // 3W
localparam integer RB_INV   = 39 + 6 * W;     // 3W  1/dir from the host
localparam integer RB_TMIN  = 39 + 9 * W;     // W
localparam integer RB_TMAX  = 39 + 10 * W;    // W
localparam integer RB_SHEAR = 39 + 11 * W;    // 3W  watertight shear constants
localparam integer RAY_BITS = 39 + 14 * W;

// hit, out of the unit
localparam integer HB_ID    = 0;              // 32
localparam integer HB_HIT   = 32;             // 1
localparam integer HB_PRIM  = 33;             // 32  source primitive id, NULL on a miss
localparam integer HB_T     = 65;             // W   +inf on a miss
localparam integer HB_U     = 65 + W;         // W   0 on a miss
localparam integer HB_V     = 65 + 2 * W;     // W   0 on a miss
localparam integer HIT_BITS = 65 + 3 * W;

// step trace record (observation only; the bench writes it out)
localparam integer TB_RAY   = 0;              // 32  ray id
localparam integer TB_KIND  = 32;             // 3   model/traverse.py K_*
localparam integer TB_NODE  = 35;             // 32  node, or first primitive (IST)
localparam integer TB_HITS  = 67;             // 8   box-hit bits, or primitive count (IST)
localparam integer TB_ACT   = 75;             // 8   A_* bits
localparam integer TB_NEXT  = 83;             // 32  next node, NULL if none
localparam integer TB_NPOP  = 115;            // 8   entries removed by a pop
localparam integer TR_BITS  = 123;

// intersection job, TRV -> IST (the slot and TRV index go above JOB_CORE)
localparam integer JB_ORG   = 0;              // 3W
localparam integer JB_DIR   = 3 * W;          // 3W
localparam integer JB_K     = 6 * W;          // 6
localparam integer JB_SHEAR = 6 * W + 6;      // 3W
localparam integer JB_TMIN  = 9 * W + 6;      // W
localparam integer JB_TMAX  = 10 * W + 6;     // W   tmax when the job is sent
localparam integer JB_HAS   = 11 * W + 6;     // 1   the ray already has a hit
localparam integer JB_ANY   = 11 * W + 7;     // 1
localparam integer JB_FIRST = 11 * W + 8;     // 32  first primitive
localparam integer JB_COUNT = 11 * W + 40;    // 17  primitives (merged lists reach 2 * 65535)
localparam integer JOB_CORE = 11 * W + 57;

// intersection result, IST -> TRV (the slot goes above RES_CORE)
localparam integer XB_FOUND = 0;              // 1
localparam integer XB_PRIM  = 1;              // 32
localparam integer XB_T     = 33;             // W
localparam integer XB_U     = 33 + W;         // W
localparam integer XB_V     = 33 + 2 * W;     // W
localparam integer RES_CORE = 33 + 3 * W;

// trace kinds and action bits (model/traverse.py)
localparam [2:0] K_TRV = 3'd0, K_BT = 3'd1, K_IST = 3'd2, K_LCHD = 3'd3, K_RCHD = 3'd4,
                 K_POST = 3'd5;
localparam [7:0] A_PUSH = 8'd1, A_POP = 8'd2, A_IST = 8'd4, A_SHD = 8'd8,
                 A_BT = 8'd16, A_DROP = 8'd32, A_HIT = 8'd64;

// counters of one TRV (32 bits each), index into its counter bus
localparam integer C_PASSES = 0;   // TRV-state passes (two-AABB: every pass)
localparam integer C_BT     = 1;   // backtrack passes (single pipeline: backtrack POSTs)
localparam integer C_PUSH   = 2;
localparam integer C_POP    = 3;   // pops that found an entry
localparam integer C_DROP   = 4;   // pushes that dropped the oldest entry
localparam integer C_JOBS   = 5;   // IST jobs sent
localparam integer C_DONE   = 6;   // rays finished
localparam integer C_OVF    = 7;   // finished rays whose stack overflowed
localparam integer C_LCHD   = 8;   // single pipeline only
localparam integer C_RCHD   = 9;
localparam integer C_POST   = 10;
localparam integer C_TRV_N  = 11;
/* verilator lint_on UNUSEDPARAM */

// float field of word i of a 64-byte memory record (tni_layout.vh word offsets)
function [W-1:0] rec_f;
    input [511:0] d;
    input integer i;
    rec_f = d[32 * i +: W];
endfunction
