// SPDX-License-Identifier: MIT
`resetall
`timescale 1ns / 1ps
`default_nettype none

// Memory-port arbiter: N line-request ports onto the one memory port of the
// T&I unit, round robin.  Memory answers in request order, so a queue of the
// granted port numbers (OUTST deep, bounding the requests in flight) routes
// each response back to the port that asked.
module tni_mem_arb #(
    parameter N         = 2,    // ports
    parameter ADDR_W    = 32,
    parameter LINE_BITS = 512,
    parameter OUTST     = 256   // requests in flight (power of two)
) (
    input  wire                  clk,
    input  wire                  rst,
    input  wire [N*ADDR_W-1:0]   s_req_addr,
    input  wire [N-1:0]          s_req_valid,
    output wire [N-1:0]          s_req_ready,
    output wire [LINE_BITS-1:0]  s_rsp_data,
    output wire [N-1:0]          s_rsp_valid,
    input  wire [N-1:0]          s_rsp_ready,
    output wire [ADDR_W-1:0]     m_req_addr,
    output wire                  m_req_valid,
    input  wire                  m_req_ready,
    input  wire [LINE_BITS-1:0]  m_rsp_data,
    input  wire                  m_rsp_valid,
    output wire                  m_rsp_ready
);

localparam IW = N > 1 ? $clog2(N) : 1;

wire [IW-1:0] idx;
wire          q_ready;
wire          a_valid;
wire [IW-1:0] head;
wire          head_valid;
/* verilator lint_off UNUSEDSIGNAL */
wire [$clog2(OUTST):0] q_count;
/* verilator lint_on UNUSEDSIGNAL */

tni_arb #(.N(N), .WIDTH(ADDR_W)) u_arb (
    .clk(clk), .rst(rst),
    .s_data(s_req_addr), .s_valid(s_req_valid), .s_ready(s_req_ready),
    .m_data(m_req_addr), .m_index(idx), .m_valid(a_valid), .m_ready(m_req_ready && q_ready));

assign m_req_valid = a_valid && q_ready;

tni_fifo #(.WIDTH(IW), .DEPTH(OUTST)) u_order (
    .clk(clk), .rst(rst),
    .s_data(idx), .s_valid(a_valid && m_req_ready && q_ready), .s_ready(q_ready),
    .m_data(head), .m_valid(head_valid), .m_ready(m_rsp_valid && m_rsp_ready), .count(q_count));

assign s_rsp_data  = m_rsp_data;
assign s_rsp_valid = (m_rsp_valid && head_valid) ? ({{(N-1){1'b0}}, 1'b1} << head) : {N{1'b0}};
assign m_rsp_ready = head_valid && s_rsp_ready[head];

endmodule

`resetall
