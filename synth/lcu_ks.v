// SPDX-License-Identifier: MIT
// yosys techmap for $lcu, the carry chain of every $alu (adders, subtracts,
// compares, a multiplier's final add): a Kogge-Stone prefix tree, log2(WIDTH)
// levels of (g, p) combines, where yosys's own map (techmap.v _90_lcu) builds a
// Brent-Kung tree of about twice that depth with fewer cells.  The _80_ prefix
// puts it ahead of _90_lcu when synth/synth.py passes both maps.
//
// Kogge, Stone, "A Parallel Algorithm for the Efficient Solution of a General
// Class of Recurrence Equations", IEEE Trans. Computers C-22(8), 1973.

(* techmap_celltype = "$lcu" *)
module _80_lcu_ks (P, G, CI, CO);
    parameter WIDTH = 2;

    (* force_downto *)
    input  [WIDTH-1:0] P, G;
    input              CI;
    (* force_downto *)
    output [WIDTH-1:0] CO;

    wire [1023:0] _TECHMAP_DO_ = "proc; opt -fast";

    integer i, j;
    (* force_downto *)
    reg [WIDTH-1:0] p, g, pn, gn;

    always @* begin
        p = P;
        g = G;
        g[0] = g[0] | (p[0] & CI);
        // level i combines each position with the one 2^i below it
        for (i = 0; (1 << i) < WIDTH; i = i + 1) begin
            pn = p;
            gn = g;
            for (j = (1 << i); j < WIDTH; j = j + 1) begin
                gn[j] = g[j] | (p[j] & g[j - (1 << i)]);
                pn[j] = p[j] & p[j - (1 << i)];
            end
            p = pn;
            g = gn;
        end
    end

    assign CO = g;
endmodule
