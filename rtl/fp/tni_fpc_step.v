// SPDX-License-Identifier: MIT
`resetall
`timescale 1ns / 1ps
`default_nettype none

// Move a float by K ulps (K > 0 toward +inf, K < 0 toward -inf) on the ordered
// encodings (+0 and -0 are one point), saturating at +-inf; a result in the
// subnormal range flushes to a zero of its sign; inf and NaN pass unchanged.
// Used to widen the ray-box interval (docs/numerics.md).  Bit-exact with
// model/fp.py step_ulps().
module tni_fpc_step #(
    parameter EXP_W = 8,   // exponent bits
    parameter MAN_W = 23,  // fraction bits
    parameter K     = 1    // signed step in ulps
) (
    input  wire [EXP_W+MAN_W:0] x,
    output reg  [EXP_W+MAN_W:0] y
);

localparam W = EXP_W + MAN_W + 1;
localparam KW = 40;  // signed working width, > W + 1 for every format
localparam signed [KW-1:0] INF_KEY = {{(KW-W+1){1'b0}}, {EXP_W{1'b1}}, {MAN_W{1'b0}}};
localparam signed [31:0] K32 = K;

wire [W-1:0]      canon;
wire              nan;
wire signed [W:0] key;

tni_fpc_key #(.EXP_W(EXP_W), .MAN_W(MAN_W)) u_key (.x(x), .canon(canon), .nan(nan), .key(key));

reg signed [KW-1:0] k2;
/* verilator lint_off UNUSEDSIGNAL */
reg        [KW-1:0] mag;   // |k2| <= INF_KEY: the top bits are always zero
/* verilator lint_on UNUSEDSIGNAL */
reg                neg;

always @* begin
    k2 = $signed({{(KW-W-1){key[W]}}, key}) + $signed({{(KW-32){K32[31]}}, K32});
    if (k2 > INF_KEY)  k2 = INF_KEY;
    if (k2 < -INF_KEY) k2 = -INF_KEY;
    neg = k2 < 0;
    mag = neg ? -k2 : k2;
    if (nan || (&x[W-2:MAN_W]))
        y = canon;                                   // inf and NaN stay
    else if (mag[W-2:MAN_W] == 0)
        y = {neg, {(W-1){1'b0}}};                    // zero or subnormal: flush
    else
        y = {neg, mag[W-2:0]};
end

endmodule

`resetall
