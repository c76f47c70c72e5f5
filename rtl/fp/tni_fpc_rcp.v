// SPDX-License-Identifier: MIT
`resetall
`timescale 1ns / 1ps
`default_nettype none

// Floating-point reciprocal y = 1/x, round to nearest even; FTZ/DAZ with tininess
// after rounding; +-0 -> +-inf, +-inf -> +-0.  The significand quotient comes
// from a restoring division unrolled over P+1 bits.  Bit-exact with model/fp.py
// rcp().
// CUTS places pipeline registers (advanced by en) at P+1 cut points: bit 0 after
// the first partial remainder, bit j (1..P) after quotient bit P-j, the last one
// ahead of the rounding; y follows x by tni_ncuts(CUTS) cycles (0: combinational,
// clk and en unused).
module tni_fpc_rcp #(
    parameter EXP_W = 8,   // exponent bits
    parameter MAN_W = 23,  // fraction bits
    parameter [31:0] CUTS = 32'd0   // pipeline registers at the cut points
) (
    input  wire                 clk,
    input  wire                 en,
    input  wire [EXP_W+MAN_W:0] x,
    output reg  [EXP_W+MAN_W:0] y
);

localparam W    = EXP_W + MAN_W + 1;
localparam P    = MAN_W + 1;
localparam EMAX = (1 << EXP_W) - 1;
localparam BIAS = (1 << (EXP_W - 1)) - 1;
localparam EW   = 16;

localparam [W-1:0] QNAN = {1'b0, {EXP_W{1'b1}}, 1'b1, {(MAN_W-1){1'b0}}};

initial begin
    if (P > 31)
        $fatal(1, "tni_fpc_rcp: MAN_W = %0d, at most 30 (32 cut points)", MAN_W);
end

// the division: remainder r (< 2M), quotient q (bits P..0 of 2^(2P) / M) and x
// itself travel together through the cut points, one generate step per bit
localparam SW = 2 * (P + 1) + W;

// quotient bit P is always 1 (2^P > M > 2^(P-1) when the fraction is not 0)
localparam [P:0] TWO_P = {1'b1, {P{1'b0}}};
wire [P:0] r0 = TWO_P - {2'b01, x[MAN_W-1:0]};
wire [SW-1:0] st0;
tni_preg #(.WIDTH(SW), .ON(CUTS[0])) u_c0 (.clk(clk), .en(en), .d({r0, TWO_P, x}), .q(st0));

genvar j;
generate
for (j = 1; j <= P; j = j + 1) begin : g_bit
    wire [SW-1:0] st_i, st;
    if (j == 1) begin : g_first
        assign st_i = st0;
    end else begin : g_next
        assign st_i = g_bit[j-1].st;
    end
    wire [P:0]    r_i = st_i[SW-1 -: P + 1];
    wire [P:0]    q_i = st_i[W +: P + 1];
    wire [W-1:0]  x_i = st_i[W-1:0];
    wire [P:0] m   = {2'b01, x_i[MAN_W-1:0]};
    wire [P:0] sh  = {r_i[P-1:0], 1'b0};
    wire [P:0] dif = sh - m;
    wire       ge  = sh >= m;
    wire [P:0] qb  = q_i | ({{P{1'b0}}, ge} << (P - j));
    tni_preg #(.WIDTH(SW), .ON(CUTS[j])) u_c (.clk(clk), .en(en), .d({ge ? dif : sh, qb, x_i}), .q(st));
    /* verilator lint_off UNUSEDSIGNAL */
    wire unused_top = r_i[P];   // r < 2M < 2^(P+1): the shift never drops a one
    /* verilator lint_on UNUSEDSIGNAL */
end
endgenerate

// rounding and packing
wire [SW-1:0]    st_p = g_bit[P].st;
wire [W-1:0]     xf = st_p[W-1:0];
wire [P:0]       r  = st_p[SW-1 -: P + 1];
wire [P:0]       q  = st_p[W +: P + 1];
wire             sx = xf[W-1];
wire [EXP_W-1:0] ex = xf[W-2:MAN_W];
wire [MAN_W-1:0] fx = xf[MAN_W-1:0];
wire [EXP_W-1:0] e_pow = 2 * BIAS - ex;   // exponent of 1/x when x is a power of two

reg [P:0]   kept_r;
reg         inc;
reg signed [EW-1:0] e_res;

always @* begin
    inc    = q[0] && ((r != 0) || q[1]);
    kept_r = {1'b0, q[P:1]} + inc;
    // 1/m in (1/2, 1): exponent -(ex - BIAS) - 1, one more on a rounding carry
    e_res  = 2 * BIAS - $signed({{(EW-EXP_W){1'b0}}, ex}) - 1 + kept_r[P];

    if (ex == EMAX && fx != 0) begin
        y = QNAN;
    end else if (ex == EMAX) begin
        y = {sx, {(W-1){1'b0}}};
    end else if (ex == 0) begin
        y = {sx, {EXP_W{1'b1}}, {MAN_W{1'b0}}};
    end else if (fx == 0) begin
        // exact power of two
        if (ex == 2 * BIAS)
            y = {sx, {(W-1){1'b0}}};
        else
            y = {sx, e_pow, {MAN_W{1'b0}}};
    end else if (e_res <= 0) begin
        y = {sx, {(W-1){1'b0}}};
    end else begin
        y = {sx, e_res[EXP_W-1:0], kept_r[MAN_W-1:0]};
    end
end

endmodule

`resetall
