// SPDX-License-Identifier: MIT
`resetall
`timescale 1ns / 1ps
`default_nettype none

// The valid/ready control of a pipelined datapath, a skid buffer at the output
// so that s_ready is registered.  LAT registers sit inside the datapath itself
// (tni_preg, clocked by `en`): this module carries their valid bits, so s_data
// is the datapath's output LAT cycles after its inputs were taken.  STAGES more
// register stages follow here.  Every register advances together unless the
// skid buffer refuses; a bubble is filled while the pipeline is stalled only by
// the skid buffer.
module tni_pipe #(
    parameter WIDTH  = 32,  // payload bits
    parameter STAGES = 1,   // register stages before the skid buffer (>= 0)
    parameter LAT    = 0    // registers inside the datapath, ahead of s_data (>= 0)
) (
    input  wire             clk,
    input  wire             rst,
    input  wire [WIDTH-1:0] s_data,
    input  wire             s_valid,
    output wire             s_ready,
    output wire             en,       // the datapath's registers advance
    output wire [WIDTH-1:0] m_data,
    output wire             m_valid,
    input  wire             m_ready
);

localparam NV = LAT + STAGES;   // valid bits

wire [WIDTH-1:0] last_data;
wire             last_valid;
wire             skid_ready;

generate
if (NV == 0) begin : g_comb
    assign last_data  = s_data;
    assign last_valid = s_valid;
    assign s_ready    = skid_ready;
    assign en         = skid_ready;
end else begin : g_regs
    reg [NV-1:0] valid_q;
    wire advance = skid_ready || !valid_q[NV-1];
    integer i;
    always @(posedge clk) begin
        if (advance) begin
            valid_q[0] <= s_valid;
            for (i = 1; i < NV; i = i + 1)
                valid_q[i] <= valid_q[i-1];
        end
        if (rst) valid_q <= {NV{1'b0}};
    end
    tni_preg #(.WIDTH(WIDTH), .ON(STAGES != 0), .N(STAGES)) u_data (.clk(clk), .en(advance),
        .d(s_data), .q(last_data));
    assign last_valid = valid_q[NV-1];
    assign s_ready    = advance;
    assign en         = advance;
end
endgenerate

tni_skid #(.WIDTH(WIDTH)) u_skid (
    .clk(clk), .rst(rst),
    .s_data(last_data), .s_valid(last_valid), .s_ready(skid_ready),
    .m_data(m_data), .m_valid(m_valid), .m_ready(m_ready)
);

`ifdef TNI_CHECKS
// ---------------------------------------------------------------- checks
// Proven alone (F_TOP_TNI_PIPE, tb/formal): the output keeps the valid/ready
// rule whatever the input does (s_valid is a pulse per beat: the datapath has
// already taken its operands), except with no registers at all (LAT + STAGES
// = 0), where the input is the skid buffer's and must keep the rule too; and
// every beat taken comes out exactly once: the
// beats in flight are the valid bits set plus what the skid buffer holds.  The
// data only moves through registers clocked by `en` (tni_preg) beside the
// valid bits; that it arrives intact is the unit benches' bit-exact check.
`ifdef F_TOP_TNI_PIPE
localparam F_TOP = 1;
`else
localparam F_TOP = 0;
`endif
tni_stream_prop #(.WIDTH(WIDTH)) f_m (
    .clk(clk), .rst(rst), .data(m_data), .valid(m_valid), .ready(m_ready));
if (NV == 0) begin : g_f_in_rule
    tni_stream_prop #(.WIDTH(WIDTH), .ASSUME(F_TOP)) f_s (
        .clk(clk), .rst(rst), .data(s_data), .valid(s_valid), .ready(s_ready));
end
`ifdef F_TOP_TNI_PIPE
wire         f_reset_done;   // a reset was seen: the state is defined
reg          f_rst_q;
wire [NV+2:0] f_in, f_out;   // beats taken and beats out
tni_f_reset #(.PROOF(1)) f_r (.clk(clk), .rst(rst), .done(f_reset_done));
tni_f_beats #(.WIDTH(NV + 3)) f_bi (.clk(clk), .rst(rst), .valid(s_valid), .ready(s_ready), .n(f_in));
tni_f_beats #(.WIDTH(NV + 3)) f_bo (.clk(clk), .rst(rst), .valid(m_valid), .ready(m_ready), .n(f_out));
always @(posedge clk)
    f_rst_q <= rst;
integer fk;
reg [NV+2:0] f_flight;   // valid bits set, the skid buffer's two registers
always @* begin
    f_flight = {{(NV+2){1'b0}}, m_valid} + {{(NV+2){1'b0}}, !skid_ready && !f_rst_q};
    for (fk = 0; fk < NV; fk = fk + 1)
        f_flight = f_flight + {{(NV+2){1'b0}}, g_regs.valid_q[fk]};
end
always @* begin
    if (f_reset_done && !rst) begin
        assert (f_in - f_out == f_flight);
        cover (f_flight == NV + 2);   // every register full
    end
end
`endif
`endif

endmodule

`resetall
