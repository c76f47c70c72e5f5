// SPDX-License-Identifier: MIT
`resetall
`timescale 1ns / 1ps
`default_nettype none

// Shared L2: BANKS banks, each a read-only, in-order, non-blocking cache (tni_l1
// with a line per record), in front of one memory port.
//
//   s_req ─► bank of the line (its low line-index bits) ─► bank[b] ─┐
//            order queue of bank numbers ───────────────────────────┴─► s_rsp, in order
//   bank[b] misses ─► memory-port arbiter (tni_mem_arb) ─► mem_*
//
// A request goes to its bank in arrival order (it waits while that bank or the
// order queue is full) and its bank number joins the order queue; the response
// leaves from the bank at the queue's head, so responses keep request order
// (the port in front, tni_mem_arb of the cores, routes them by that order).  A
// bank sees its lines' addresses with the bank bits taken out, so that every set
// of every bank is used; its line requests get them back.  Every bank takes a
// memory response at once (tni_l1's fill FIFOs): the shared memory port never
// waits on a bank whose output is held up.
module tni_l2 #(
    parameter ADDR_W    = 32,
    parameter LINE_BITS = 512,
    parameter BANKS     = 2,     // power of two
    parameter SETS      = 512,   // per bank (power of two)
    parameter WAYS      = 8,     // power of two
    parameter PEND      = 256,   // requests in flight per bank (power of two)
    parameter MSHR      = 64,    // outstanding misses per bank (power of two)
    parameter OUTST     = 1024,  // requests in flight through the L2 (power of two)
    parameter STALL_SEED = 0     // verification: random stalls inside (0 = off)
) (
    input  wire                  clk,
    input  wire                  rst,
    input  wire [ADDR_W-1:0]     s_req_addr,
    input  wire                  s_req_valid,
    output wire                  s_req_ready,
    output wire [LINE_BITS-1:0]  s_rsp_data,
    output wire                  s_rsp_valid,
    input  wire                  s_rsp_ready,
    output wire [ADDR_W-1:0]     mem_req_addr,
    output wire                  mem_req_valid,
    input  wire                  mem_req_ready,
    input  wire [LINE_BITS-1:0]  mem_rsp_data,
    input  wire                  mem_rsp_valid,
    output wire                  mem_rsp_ready,
    output reg  [31:0]           cnt_hits,
    output reg  [31:0]           cnt_misses
);

localparam LB = $clog2(LINE_BITS / 8);             // byte offset bits in a line
localparam BB = BANKS > 1 ? $clog2(BANKS) : 0;     // bank bits
localparam BI = BANKS > 1 ? BB : 1;                // a bank number's width
localparam AW = ADDR_W - BB;                       // a bank's address bits

generate
if (BANKS < 1 || (BANKS & (BANKS - 1)) != 0) begin : g_bad_banks
    tni_l2_BANKS_must_be_a_power_of_two u_error ();
end
endgenerate

wire [BI-1:0] bank;
wire [AW-1:0] bank_addr;
generate
if (BANKS > 1) begin : g_split
    assign bank      = s_req_addr[LB +: BB];
    assign bank_addr = {s_req_addr[ADDR_W-1:LB+BB], s_req_addr[LB-1:0]};
end else begin : g_one
    assign bank      = 1'b0;
    assign bank_addr = s_req_addr;
end
endgenerate

// ---------------------------------------------------------------- order
wire          q_ready;
wire [BI-1:0] head;
wire          head_valid;
wire [BANKS-1:0] b_s_ready, b_m_valid;
wire [BANKS*LINE_BITS-1:0] b_m_data;
/* verilator lint_off UNUSEDSIGNAL */
wire [$clog2(OUTST):0] q_count;
/* verilator lint_on UNUSEDSIGNAL */

assign s_req_ready = q_ready && b_s_ready[bank];
tni_fifo #(.WIDTH(BI), .DEPTH(OUTST)) u_order (
    .clk(clk), .rst(rst),
    .s_data(bank), .s_valid(s_req_valid && s_req_ready), .s_ready(q_ready),
    .m_data(head), .m_valid(head_valid), .m_ready(s_rsp_valid && s_rsp_ready), .count(q_count));

assign s_rsp_valid = head_valid && b_m_valid[head];
assign s_rsp_data  = b_m_data[head*LINE_BITS +: LINE_BITS];

// ---------------------------------------------------------------- banks
wire [BANKS*AW-1:0]        b_req_addr;
wire [BANKS-1:0]           b_req_valid, b_req_ready, b_rsp_valid, b_rsp_ready;
wire [LINE_BITS-1:0]       b_rsp_data;     // the memory's response, to the bank it is for
wire [BANKS*ADDR_W-1:0]    b_mem_addr;
wire [BANKS*32-1:0]        b_hits, b_misses;
genvar g;
generate
for (g = 0; g < BANKS; g = g + 1) begin : g_bank
    /* verilator lint_off UNUSEDSIGNAL */
    wire unused_user;
    /* verilator lint_on UNUSEDSIGNAL */
    tni_l1 #(.ADDR_W(AW), .REC_BITS(LINE_BITS), .LINE_RECS(1), .SETS(SETS), .WAYS(WAYS),
             .PEND(PEND), .MSHR(MSHR), .USER_W(1), .STALL_SEED(STALL_SEED == 0 ? 0 : STALL_SEED + g)) u_bank (
        .clk(clk), .rst(rst),
        .s_addr(bank_addr), .s_user(1'b0), .s_bypass(1'b0),
        .s_valid(s_req_valid && q_ready && bank == g), .s_ready(b_s_ready[g]),
        .m_data(b_m_data[g*LINE_BITS +: LINE_BITS]), .m_user(unused_user), .m_valid(b_m_valid[g]),
        .m_ready(s_rsp_ready && head_valid && head == g),
        .mem_req_addr(b_req_addr[g*AW +: AW]), .mem_req_valid(b_req_valid[g]),
        .mem_req_ready(b_req_ready[g]),
        .mem_rsp_data(b_rsp_data), .mem_rsp_valid(b_rsp_valid[g]),
        .mem_rsp_ready(b_rsp_ready[g]),
        .cnt_hits(b_hits[g*32 +: 32]), .cnt_misses(b_misses[g*32 +: 32]));
    // the bank's line address with its bank bits put back
    if (BANKS > 1) begin : g_addr
        wire [AW-1:0] a = b_req_addr[g*AW +: AW];
        wire [BI-1:0] bn = g;
        assign b_mem_addr[g*ADDR_W +: ADDR_W] = {a[AW-1:LB], bn, a[LB-1:0]};
    end else begin : g_addr1
        assign b_mem_addr[g*ADDR_W +: ADDR_W] = b_req_addr[g*AW +: AW];
    end
end
endgenerate

tni_mem_arb #(.N(BANKS), .ADDR_W(ADDR_W), .LINE_BITS(LINE_BITS), .OUTST(BANKS * MSHR)) u_mem_arb (
    .clk(clk), .rst(rst),
    .s_req_addr(b_mem_addr), .s_req_valid(b_req_valid), .s_req_ready(b_req_ready),
    .s_rsp_data(b_rsp_data), .s_rsp_valid(b_rsp_valid), .s_rsp_ready(b_rsp_ready),
    .m_req_addr(mem_req_addr), .m_req_valid(mem_req_valid), .m_req_ready(mem_req_ready),
    .m_rsp_data(mem_rsp_data), .m_rsp_valid(mem_rsp_valid), .m_rsp_ready(mem_rsp_ready));

// ------------------------------------------------------------- counters
integer k;
always @* begin
    cnt_hits   = 32'd0;
    cnt_misses = 32'd0;
    for (k = 0; k < BANKS; k = k + 1) begin
        cnt_hits   = cnt_hits + b_hits[k*32 +: 32];
        cnt_misses = cnt_misses + b_misses[k*32 +: 32];
    end
end

endmodule

`resetall
