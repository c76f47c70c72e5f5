// SPDX-License-Identifier: MIT
`resetall
`timescale 1ns / 1ps
`default_nettype none

// Move a float by K ulps (K > 0 toward +inf, K < 0 toward -inf) on the ordered
// encodings (+0 and -0 are one point), saturating at +-inf; a result in the
// subnormal range flushes to a zero of its sign (+0 when it lands on zero);
// subnormal inputs count as zero; inf and NaN pass unchanged.  Used to widen the
// ray-box interval (docs/numerics.md).  Bit-exact with model/fp.py step_ulps().
//
// Sign-magnitude throughout: a move away from zero is mag + |K|, a move toward
// zero is mag - |K|; one past zero lands below the first normal (|K| < 2^MAN_W)
// and flushes.  Both sums and every range test are against constants and run side
// by side, so the path is one short adder and a select (not negate, add, clamp
// and negate again).
module tni_fpc_step #(
    parameter EXP_W = 8,   // exponent bits
    parameter MAN_W = 23,  // fraction bits
    parameter K     = 1    // signed step in ulps, 0 < |K| < 2^MAN_W
) (
    input  wire [EXP_W+MAN_W:0] x,
    output reg  [EXP_W+MAN_W:0] y
);

localparam W  = EXP_W + MAN_W + 1;
localparam M  = W - 1;                       // magnitude bits
localparam KA = K < 0 ? -K : K;
localparam [M:0] KAM = KA[M:0];
localparam [M:0] INF = {1'b0, {EXP_W{1'b1}}, {MAN_W{1'b0}}};
localparam [M:0] ONE_BINADE = {{EXP_W{1'b0}}, 1'b1, {MAN_W{1'b0}}};   // 2^MAN_W: the first normal

initial begin
    if (K == 0 || KA >= (1 << MAN_W))
        $fatal(1, "tni_fpc_step: K = %0d, need 0 < |K| < 2^MAN_W", K);
end

wire [EXP_W-1:0] e = x[M-1:MAN_W];
wire             special = &e;                    // inf or NaN
wire [W-1:0]     canon;
wire [M-1:0]     mag_k;     // magnitude, subnormals as zero
wire             neg_k;
/* verilator lint_off UNUSEDSIGNAL */
wire             unused_nan;
/* verilator lint_on UNUSEDSIGNAL */
tni_fpc_key #(.EXP_W(EXP_W), .MAN_W(MAN_W)) u_key (.x(x), .canon(canon), .nan(unused_nan),
    .neg(neg_k), .mag(mag_k));

wire [M:0] mag  = {1'b0, mag_k};
wire       pos  = !neg_k;   // at or above zero
wire       away = pos == (K > 0);                 // the move grows the magnitude

wire [M:0] m_up   = mag + KAM;                    // away from zero
wire [M:0] m_down = mag - KAM;                    // toward zero, not past it
wire       sat    = mag > INF - KAM;              // away: beyond inf
wire       past   = mag < KAM;
wire       landed = mag == KAM;                   // exactly zero: +0
// the result is below the first normal, so it flushes
wire       tiny_up   = mag < ONE_BINADE - KAM;
wire       tiny_down = mag < ONE_BINADE + KAM;

always @* begin
    if (special)
        y = canon;                                               // inf and NaN stay
    else if (away)
        y = sat ? {!pos, INF[M-1:0]} :
            tiny_up ? {!pos, {M{1'b0}}} : {!pos, m_up[M-1:0]};
    else if (landed)
        y = {1'b0, {M{1'b0}}};
    else if (past)
        y = {pos, {M{1'b0}}};                                    // past zero: tiny
    else
        y = tiny_down ? {!pos, {M{1'b0}}} : {!pos, m_down[M-1:0]};
end

/* verilator lint_off UNUSEDSIGNAL */
wire unused_carry = m_up[M] ^ m_down[M];   // never set where the sum is used
/* verilator lint_on UNUSEDSIGNAL */

endmodule

`resetall
