// SPDX-License-Identifier: MIT
`resetall
`timescale 1ns / 1ps
`default_nettype none

// The checks' reset bookkeeping (under `TNI_CHECKS; see tni_stream_prop): `done`
// is high once a reset has been seen, from when a block's state is defined and
// its invariants hold.  PROOF = 1 where the block is the top of a proof: the
// first cycle is a reset (assumed) and every later cycle comes after one
// (asserted), so an induction never starts from a state before the reset.
module tni_f_reset #(
    /* verilator lint_off UNUSEDPARAM */
    parameter PROOF = 0   // used under `TNI_CHECKS only
    /* verilator lint_on UNUSEDPARAM */
) (
    input  wire clk,
    input  wire rst,
    output reg  done
);

`ifdef TNI_CHECKS
/* verilator lint_off UNUSEDSIGNAL */
reg past;   // a clock edge has been seen (read where PROOF)
/* verilator lint_on UNUSEDSIGNAL */
initial begin
    past = 1'b0;
    done = 1'b0;
end
always @(posedge clk) begin
    past <= 1'b1;
    if (rst) done <= 1'b1;
end
generate
if (PROOF != 0) begin : g_proof
    always @* begin
        if (!past) assume (rst);
        else assert (done);
    end
end
endgenerate
`else
initial done = 1'b0;
/* verilator lint_off UNUSEDSIGNAL */
wire unused = clk ^ rst;
/* verilator lint_on UNUSEDSIGNAL */
`endif

endmodule

`resetall
