// SPDX-License-Identifier: MIT
`resetall
`timescale 1ns / 1ps
`default_nettype none

// Round-robin stream arbiter, N inputs to one output.  The grant rotates past
// the last winner, so every waiting input is served within N transfers.  The
// output carries the winner's index; the choice depends on the valids only.
// HOLD = 1 keeps a grant that m_ready refused until its transfer, so the output
// follows the valid/ready rule (valid and data held until the transfer) when
// its inputs do.  HOLD = 0 chooses afresh every cycle: only for arbitrating
// over readies (tni_top's ray distributor), where the rule does not apply.
module tni_arb #(
    parameter N     = 2,   // inputs (>= 1)
    parameter WIDTH = 32,  // payload bits per input
    parameter HOLD  = 1    // 1: a refused grant holds until its transfer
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
reg           locked;   // the output was refused last cycle: keep its grant
reg  [IW-1:0] held;

generate
if (N < 1) begin : g_bad_n
    tni_arb_N_must_be_at_least_1 u_error ();
end
if (HOLD != 0 && HOLD != 1) begin : g_bad_hold
    tni_arb_HOLD_must_be_0_or_1 u_error ();
end
endgenerate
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

wire          keep  = HOLD != 0 && locked;
wire [IW-1:0] grant = keep ? held : pick;
wire          gv    = keep ? s_valid[held] : found;

assign m_valid = gv;
assign m_index = grant;
assign m_data  = s_data[grant * WIDTH +: WIDTH];
assign s_ready = (gv && m_ready) ? ({{(N-1){1'b0}}, 1'b1} << grant) : {N{1'b0}};

always @(posedge clk) begin
    if (gv && m_ready)
        last <= grant;
    locked <= gv && !m_ready;
    held   <= grant;
    if (rst) begin
        last   <= LAST0[IW-1:0];
        locked <= 1'b0;
    end
end

endmodule

`resetall
