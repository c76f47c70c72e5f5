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

endmodule

`resetall
