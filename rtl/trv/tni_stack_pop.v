// SPDX-License-Identifier: MIT
`resetall
`timescale 1ns / 1ps
`default_nettype none

// What a pop of the short stack would do (docs/traversal.md), combinational:
// the topmost entry below `sp` whose entry distance is <= tmax (entries beyond
// tmax are skipped and removed).  It reads the stack alone, not the pass's
// decision, so the TRV computes it at stage D beside the step and applies it at
// stage E (tni_stack_next).
module tni_stack_pop #(
    parameter EXP_W = 8,
    parameter MAN_W = 23,
    parameter DEPTH = 8      // entries (>= 1)
) (
    input  wire [32*DEPTH-1:0]         sn,        // nodes, entry 0 the oldest
    input  wire [W*DEPTH-1:0]          se,        // entry distances
    input  wire [PW-1:0]               sp,        // entries in use
    input  wire [W-1:0]                tmax,
    output reg                         found,     // a pop finds an entry
    output wire [31:0]                 node,      // ... this one
    output reg  [PW-1:0]               pop_sp,    // ... at this index: the stack pointer after the pop
    output wire [7:0]                  npop,      // entries a pop removes, skipped ones included
    output wire                        full       // a push drops the oldest entry
);

localparam W  = EXP_W + MAN_W + 1;
localparam PW = $clog2(DEPTH + 1);

wire [DEPTH-1:0] le;
/* verilator lint_off UNUSEDSIGNAL */
wire [DEPTH-1:0] unused_lt;
/* verilator lint_on UNUSEDSIGNAL */
genvar g;
generate
for (g = 0; g < DEPTH; g = g + 1) begin : g_le
    tni_fpc_le #(.EXP_W(EXP_W), .MAN_W(MAN_W)) u_le (
        .a(se[g * W +: W]), .b(tmax), .le(le[g]), .lt(unused_lt[g]));
end
endgenerate

integer j;
always @* begin
    found  = 1'b0;
    pop_sp = {PW{1'b0}};
    for (j = 0; j < DEPTH; j = j + 1)
        if (j < sp && le[j]) begin
            found  = 1'b1;
            pop_sp = j[PW-1:0];
        end
end
assign node = sn[pop_sp * 32 +: 32];
assign npop = {{(8-PW){1'b0}}, sp - pop_sp};
assign full = {{(32-PW){1'b0}}, sp} == DEPTH;

endmodule

`resetall
