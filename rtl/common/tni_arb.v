// SPDX-License-Identifier: MIT
`resetall
`timescale 1ns / 1ps
`default_nettype none

// Round-robin stream arbiter, N inputs to one output.  The grant rotates past
// the last winner, so every waiting input is served within N transfers.  The
// output carries the winner's index; the choice depends on the valids only.
module tni_arb #(
    parameter N     = 2,   // inputs (>= 1)
    parameter WIDTH = 32   // payload bits per input
) (
    input  wire                     clk,
    input  wire                     rst,
    input  wire [N*WIDTH-1:0]       s_data,
    input  wire [N-1:0]             s_valid,
    output wire [N-1:0]             s_ready,
    output wire [WIDTH-1:0]         m_data,
    output wire [IW-1:0]            m_index,
    output wire                     m_valid,
    input  wire                     m_ready
);

localparam IW = N > 1 ? $clog2(N) : 1;

localparam integer LAST0 = N - 1;    // so that input 0 wins first

reg  [IW-1:0] last;   // last winner
reg  [IW-1:0] pick;
reg           found;
integer       i;
/* verilator lint_off UNUSEDSIGNAL */
integer       c;      // only its low IW bits name an input
/* verilator lint_on UNUSEDSIGNAL */

always @* begin
    pick  = {IW{1'b0}};
    found = 1'b0;
    for (i = 1; i <= N; i = i + 1) begin
        c = ({{(32-IW){1'b0}}, last} + i) % N;
        if (!found && s_valid[c]) begin
            pick  = c[IW-1:0];
            found = 1'b1;
        end
    end
end

assign m_valid = found;
assign m_index = pick;
assign m_data  = s_data[pick * WIDTH +: WIDTH];
assign s_ready = (found && m_ready) ? ({{(N-1){1'b0}}, 1'b1} << pick) : {N{1'b0}};

always @(posedge clk) begin
    if (found && m_ready)
        last <= pick;
    if (rst)
        last <= LAST0[IW-1:0];
end

endmodule

`resetall
