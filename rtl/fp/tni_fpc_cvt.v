// SPDX-License-Identifier: MIT
`resetall
`timescale 1ns / 1ps
`default_nettype none

// Format conversion, combinational: x in the format EXP_W/MAN_W to y in
// OUT_EXP_W/OUT_MAN_W, rounded by rm (tni_bus.vh RM_*) in tni_fpc_round.
// DAZ on the input, FTZ with tininess after rounding on the output, overflow by
// the mode, canonical NaN: the rules of docs/numerics.md, bit-exact with
// model/fp.py's quantize.  The TRV rounds the IST's hit distance up into the box
// format with it (its box-test tmax).  A wider output is exact.
module tni_fpc_cvt #(
    parameter EXP_W     = 8,    // input exponent bits
    parameter MAN_W     = 23,   // input fraction bits
    parameter OUT_EXP_W = 8,    // output exponent bits
    parameter OUT_MAN_W = 15    // output fraction bits
) (
    input  wire [EXP_W+MAN_W:0]         x,
    input  wire [1:0]                   rm,
    output reg  [OUT_EXP_W+OUT_MAN_W:0] y
);

localparam W    = EXP_W + MAN_W + 1;
localparam OW   = OUT_EXP_W + OUT_MAN_W + 1;
localparam P    = OUT_MAN_W + 1;                 // kept bits with the leading one
localparam CUTB = MAN_W > OUT_MAN_W ? MAN_W - OUT_MAN_W : 0;   // fraction bits dropped
localparam EMAX = (1 << EXP_W) - 1;
localparam OMAX = (1 << OUT_EXP_W) - 1;
localparam EW   = 16;                           // signed exponent arithmetic
localparam signed [EW-1:0] REBIAS = ((1 << (OUT_EXP_W - 1)) - 1) - ((1 << (EXP_W - 1)) - 1);

`include "tni_layout.vh"
`include "tni_bus.vh"   // RM_* rounding modes

localparam [OW-1:0] QNAN = {1'b0, {OUT_EXP_W{1'b1}}, 1'b1, {(OUT_MAN_W-1){1'b0}}};

wire             s = x[W-1];
wire [EXP_W-1:0] e = x[W-2:MAN_W];
wire [MAN_W-1:0] f = x[MAN_W-1:0];

// the significand with its leading one: its top P bits are the kept ones, and
// when bits are dropped the next is the round bit and the rest the sticky bits
wire [MAN_W:0] sig = {1'b1, f};
wire [P-1:0]   kept;
wire           rbit, sbit;
generate
if (CUTB > 0) begin : g_round
    assign kept = sig[MAN_W -: P];
    assign rbit = sig[CUTB-1];
    if (CUTB > 1) begin : g_sticky
        assign sbit = |sig[CUTB-2:0];
    end else begin : g_no_sticky
        assign sbit = 1'b0;
    end
end else if (OUT_MAN_W == MAN_W) begin : g_same
    assign kept = sig;
    assign rbit = 1'b0;
    assign sbit = 1'b0;
end else begin : g_pad
    // a wider fraction holds every input bit
    assign kept = {sig, {(OUT_MAN_W - MAN_W){1'b0}}};
    assign rbit = 1'b0;
    assign sbit = 1'b0;
end
endgenerate

wire [P:0] kept_r;
wire       ovf_max;
/* verilator lint_off UNUSEDSIGNAL */   // a conversion has no exact zero sum
wire       neg_zero;
/* verilator lint_on UNUSEDSIGNAL */
tni_fpc_round #(.P(P)) u_round (.rm(rm), .sign(s), .kept(kept), .rbit(rbit), .sbit(sbit),
                                .rounded(kept_r), .ovf_max(ovf_max), .neg_zero(neg_zero));

/* verilator lint_off UNUSEDSIGNAL */   // only the low OUT_EXP_W bits of a normal result
wire signed [EW-1:0] e_res = $signed({{(EW-EXP_W){1'b0}}, e}) + REBIAS
                           + $signed({{(EW-1){1'b0}}, kept_r[P]});
/* verilator lint_on UNUSEDSIGNAL */

always @* begin
    if (e == EMAX[EXP_W-1:0]) begin
        y = f != 0 ? QNAN : {s, {OUT_EXP_W{1'b1}}, {OUT_MAN_W{1'b0}}};   // NaN, inf
    end else if (e == 0 || e_res <= 0) begin
        y = {s, {(OW-1){1'b0}}};                     // DAZ; FTZ after rounding
    end else if (e_res >= OMAX) begin
        if (ovf_max)
            y = {s, {(OUT_EXP_W-1){1'b1}}, 1'b0, {OUT_MAN_W{1'b1}}};
        else
            y = {s, {OUT_EXP_W{1'b1}}, {OUT_MAN_W{1'b0}}};
    end else begin
        y = {s, e_res[OUT_EXP_W-1:0], kept_r[OUT_MAN_W-1:0]};   // a carry leaves the fraction 0
    end
end

endmodule

`resetall
