// SPDX-License-Identifier: MIT
`resetall
`timescale 1ns / 1ps
`default_nettype none

// Floating-point reciprocal y = 1/x, combinational, round to nearest even;
// FTZ/DAZ with tininess after rounding; +-0 -> +-inf, +-inf -> +-0.  The
// significand quotient comes from a restoring division unrolled over P+1 bits.
// Bit-exact with model/fp.py rcp().
module tni_fpc_rcp #(
    parameter EXP_W = 8,   // exponent bits
    parameter MAN_W = 23   // fraction bits
) (
    input  wire [EXP_W+MAN_W:0] x,
    output reg  [EXP_W+MAN_W:0] y
);

localparam W    = EXP_W + MAN_W + 1;
localparam P    = MAN_W + 1;
localparam EMAX = (1 << EXP_W) - 1;
localparam BIAS = (1 << (EXP_W - 1)) - 1;
localparam EW   = 16;

localparam [W-1:0] QNAN = {1'b0, {EXP_W{1'b1}}, 1'b1, {(MAN_W-1){1'b0}}};

wire             sx = x[W-1];
wire [EXP_W-1:0] ex = x[W-2:MAN_W];
wire [MAN_W-1:0] fx = x[MAN_W-1:0];
wire [P-1:0]     m  = {1'b1, fx};

wire [EXP_W-1:0] e_pow = 2 * BIAS - ex;   // exponent of 1/x when x is a power of two

reg [P:0]   r;          // partial remainder, < 2M
reg [P:0]   q;          // quotient bits P..0 of 2^(2P) / M
reg [P:0]   kept_r;
reg         inc;
reg signed [EW-1:0] e_res;
integer i;

always @* begin
    // quotient bit P is always 1 (2^P > M > 2^(P-1) when fx != 0)
    q = {(P+1){1'b0}};
    q[P] = 1'b1;
    r = (1 << P) - m;
    for (i = P - 1; i >= 0; i = i - 1) begin
        r = r << 1;
        if (r >= {1'b0, m}) begin
            r = r - m;
            q[i] = 1'b1;
        end
    end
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
