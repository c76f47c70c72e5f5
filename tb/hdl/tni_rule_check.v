// SPDX-License-Identifier: MIT
`resetall
`timescale 1ns / 1ps
`default_nettype none

// The valid/ready rule, checked on one stream (simulation only): once valid is
// high, valid and data hold until the transfer.  Counts the cycles that break
// it (never cleared by rst: a reset mid-frame keeps the count) and prints the
// first few with the stream's name.
module tni_rule_check #(
    parameter WIDTH = 32,
    parameter NAME  = "stream"
) (
    input  wire             clk,
    input  wire             rst,
    input  wire [WIDTH-1:0] data,
    input  wire             valid,
    input  wire             ready,
    output reg  [31:0]      errors
);

reg             waiting;   // valid and not ready at the last edge
reg [WIDTH-1:0] last;

initial errors = 32'd0;

always @(posedge clk) begin
    if (!rst && waiting && (!valid || data !== last)) begin
        if (errors < 4)
            $display("valid/ready rule: %0s: %0s while valid was high and ready low", NAME,
                     valid ? "data changed" : "valid dropped");
        errors <= errors + 1'b1;
    end
    waiting <= valid && !ready && !rst;
    last    <= data;
end

endmodule

`resetall
