// SPDX-License-Identifier: MIT
`resetall
`timescale 1ns / 1ps
`default_nettype none

// Memory-port arbiter: N line-request ports onto the one memory port of the
// T&I unit, round robin (FIRST: a class of ports served first, tni_arb).
// Memory answers in request order, so a queue of the granted port numbers
// (OUTST deep, bounding the requests in flight) routes each response back to
// the port that asked.  Requests wait here, where FIRST orders them, once
// OUTST are in flight.
module tni_mem_arb #(
    parameter N         = 2,    // ports
    parameter ADDR_W    = 32,
    parameter LINE_BITS = 512,
    parameter OUTST     = 256,  // requests in flight (power of two)
    parameter FIRST     = 0     // ports served first (bit i: port i)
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

tni_arb #(.N(N), .WIDTH(ADDR_W), .FIRST(FIRST)) u_arb (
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

`ifdef TNI_CHECKS
// ---------------------------------------------------------------- checks
// A response goes to one port, only while a request is in flight.  Proven
// alone (F_TOP_TNI_MEM_ARB, tb/formal; bounded: the order queue's contents are
// inside tni_fifo): against a memory that answers in request order with the
// request's address as data, and ports whose requests carry their port number
// and a sequence number, every response reaches the port that asked, in that
// port's order; requests and responses keep the valid/ready rule.
`ifdef F_TOP_TNI_MEM_ARB
localparam F_TOP = 1;
`else
localparam F_TOP = 0;
`endif
always @* begin
    assert ($onehot0(s_rsp_valid));
    if (m_rsp_ready) assert (head_valid);
end
tni_stream_prop #(.WIDTH(ADDR_W)) f_m_req (
    .clk(clk), .rst(rst), .data(m_req_addr), .valid(m_req_valid), .ready(m_req_ready));
tni_stream_prop #(.WIDTH(LINE_BITS), .ASSUME(F_TOP)) f_m_rsp (
    .clk(clk), .rst(rst), .data(m_rsp_data), .valid(m_rsp_valid), .ready(m_rsp_ready));
`ifdef F_TOP_TNI_MEM_ARB
localparam SB = ADDR_W - IW;   // sequence bits of a port's request address
wire             f_reset_done;       // a reset was seen: the state is defined
reg  [ADDR_W-1:0] f_q [0:OUTST-1];   // the addresses in flight, in memory's order
wire [IW+8:0]    f_req, f_rsp;       // memory-side requests and responses
tni_f_reset #(.PROOF(1)) f_r (.clk(clk), .rst(rst), .done(f_reset_done));
tni_f_beats #(.WIDTH(IW + 9)) f_bq (.clk(clk), .rst(rst), .valid(m_req_valid), .ready(m_req_ready), .n(f_req));
tni_f_beats #(.WIDTH(IW + 9)) f_br (.clk(clk), .rst(rst), .valid(m_rsp_valid), .ready(m_rsp_ready), .n(f_rsp));
always @(posedge clk)
    if (m_req_valid && m_req_ready) f_q[f_req % OUTST] <= m_req_addr;
always @* begin
    if (m_rsp_valid) assume (f_req != f_rsp && m_rsp_data == {{(LINE_BITS-ADDR_W){1'b0}}, f_q[f_rsp % OUTST]});
end
genvar fp;
for (fp = 0; fp < N; fp = fp + 1) begin : g_f_port
    wire [SB-1:0] f_sent, f_got;   // port fp's requests and responses
    tni_f_beats #(.WIDTH(SB)) f_bs (.clk(clk), .rst(rst), .valid(s_req_valid[fp]), .ready(s_req_ready[fp]),
        .n(f_sent));
    tni_f_beats #(.WIDTH(SB)) f_bg (.clk(clk), .rst(rst), .valid(s_rsp_valid[fp]), .ready(s_rsp_ready[fp]),
        .n(f_got));
    tni_stream_prop #(.WIDTH(ADDR_W), .ASSUME(1)) f_s (
        .clk(clk), .rst(rst), .data(s_req_addr[fp * ADDR_W +: ADDR_W]), .valid(s_req_valid[fp]),
        .ready(s_req_ready[fp]));
    always @* begin
        if (s_req_valid[fp]) assume (s_req_addr[fp * ADDR_W +: ADDR_W] == {fp[IW-1:0], f_sent});
        if (f_reset_done && !rst && s_rsp_valid[fp]) begin
            assert (s_rsp_data[ADDR_W-1:0] == {fp[IW-1:0], f_got});
            cover (f_got == 1);   // answered twice
        end
    end
end
`endif
`endif

endmodule

`resetall
