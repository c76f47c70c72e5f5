// SPDX-License-Identifier: MIT
`resetall
`timescale 1ns / 1ps
`default_nettype none

// The checks every block with one input and one output stream shares (under
// `TNI_CHECKS, see tni_stream_prop): the valid/ready rule on both streams (on
// the input an assumption where PROOF, the block being the top of a proof) and
// the reset bookkeeping (tni_f_reset): `done` once a reset was seen.
module tni_f_pass #(
    parameter WIDTH = 32,
    parameter PROOF = 0
) (
    input  wire             clk,
    input  wire             rst,
    input  wire [WIDTH-1:0] s_data,
    input  wire             s_valid,
    input  wire             s_ready,
    input  wire [WIDTH-1:0] m_data,
    input  wire             m_valid,
    input  wire             m_ready,
    output wire             done
);

tni_stream_prop #(.WIDTH(WIDTH), .ASSUME(PROOF)) f_s (
    .clk(clk), .rst(rst), .data(s_data), .valid(s_valid), .ready(s_ready));
tni_stream_prop #(.WIDTH(WIDTH)) f_m (
    .clk(clk), .rst(rst), .data(m_data), .valid(m_valid), .ready(m_ready));
tni_f_reset #(.PROOF(PROOF)) f_r (.clk(clk), .rst(rst), .done(done));

endmodule

`resetall
