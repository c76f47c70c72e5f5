// SPDX-License-Identifier: MIT
`resetall
`timescale 1ns / 1ps
`default_nettype none

// A pipeline register inside a datapath: q follows d one clock later when en
// (the stream's advance, tni_pipe) is high; with ON = 0 it is a wire.  Datapath
// registers have no reset: the valid bits beside them (tni_pipe) do.  N > 1
// chains N of them (an operand that waits N stages for its use).  KEEP = 1
// marks the registers tni_keep = 1: the synthesis flow (synth/synth.py) keeps them
// apart from identical ones, so that a copy per load can cut a high fan-out
// (one register driving several multipliers' partial products).
module tni_preg #(
    parameter WIDTH = 1,
    parameter ON    = 1,    // 0: no register, q = d
    parameter N     = 1,    // registers in series when ON
    /* verilator lint_off UNUSEDPARAM */
    parameter KEEP  = 0     // 1: synthesis does not merge these with identical registers (an attribute yosys reads)
    /* verilator lint_on UNUSEDPARAM */
) (
    input  wire             clk,
    input  wire             en,
    input  wire [WIDTH-1:0] d,
    output wire [WIDTH-1:0] q
);

generate
if (ON == 0 || N == 0) begin : g_wire
    assign q = d;
    /* verilator lint_off UNUSEDSIGNAL */
    wire unused = clk ^ en;
    /* verilator lint_on UNUSEDSIGNAL */
end else begin : g_regs
    (* tni_keep = KEEP *) reg [WIDTH-1:0] r [0:N-1];
    integer i;
    always @(posedge clk)
        if (en) begin
            r[0] <= d;
            for (i = 1; i < N; i = i + 1)
                r[i] <= r[i-1];
        end
    assign q = r[N-1];
end
endgenerate

endmodule

`resetall
