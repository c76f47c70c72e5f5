// SPDX-License-Identifier: MIT
`resetall
`timescale 1ns / 1ps
`default_nettype none

// STAGES register stages behind a combinational datapath, valid/ready on both
// sides, a skid buffer at the output so that s_ready is registered.  The stages
// advance together unless the skid buffer refuses; a bubble is filled while the
// pipeline is stalled only by the skid buffer.
module tni_pipe #(
    parameter WIDTH  = 32,  // payload bits
    parameter STAGES = 1    // register stages before the skid buffer (>= 0)
) (
    input  wire             clk,
    input  wire             rst,
    input  wire [WIDTH-1:0] s_data,
    input  wire             s_valid,
    output wire             s_ready,
    output wire [WIDTH-1:0] m_data,
    output wire             m_valid,
    input  wire             m_ready
);

wire [WIDTH-1:0] last_data;
wire             last_valid;
wire             skid_ready;

generate
if (STAGES == 0) begin : g_comb
    assign last_data  = s_data;
    assign last_valid = s_valid;
    assign s_ready    = skid_ready;
end else begin : g_regs
    reg [WIDTH-1:0] data_q [0:STAGES-1];
    reg [STAGES-1:0] valid_q;
    wire advance = skid_ready || !valid_q[STAGES-1];
    integer i;
    always @(posedge clk) begin
        if (advance) begin
            data_q[0]  <= s_data;
            valid_q[0] <= s_valid;
            for (i = 1; i < STAGES; i = i + 1) begin
                data_q[i]  <= data_q[i-1];
                valid_q[i] <= valid_q[i-1];
            end
        end
        if (rst) valid_q <= {STAGES{1'b0}};
    end
    assign last_data  = data_q[STAGES-1];
    assign last_valid = valid_q[STAGES-1];
    assign s_ready    = advance;
end
endgenerate

tni_skid #(.WIDTH(WIDTH)) u_skid (
    .clk(clk), .rst(rst),
    .s_data(last_data), .s_valid(last_valid), .s_ready(skid_ready),
    .m_data(m_data), .m_valid(m_valid), .m_ready(m_ready)
);

endmodule

`resetall
