// SPDX-License-Identifier: MIT
`resetall
`timescale 1ns / 1ps
`default_nettype none

// The transfers on one stream since the last reset, modulo 2^WIDTH: a proof's
// beat numbers (under `TNI_CHECKS; the benches never use it, synthesis never
// sees it).
module tni_f_beats #(
    parameter WIDTH = 8
) (
    input  wire             clk,
    input  wire             rst,
    input  wire             valid,
    input  wire             ready,
    output reg  [WIDTH-1:0] n
);

initial n = {WIDTH{1'b0}};
always @(posedge clk) begin
    if (valid && ready) n <= n + 1'b1;
    if (rst) n <= {WIDTH{1'b0}};
end

endmodule

`resetall
