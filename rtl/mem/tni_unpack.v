// SPDX-License-Identifier: MIT
`resetall
`timescale 1ns / 1ps
`default_nettype none

// A memory record as its L1 returns it -> the record's full layout, the one the
// datapaths read (tni_layout.vh word offsets).  PACKED = 0: the record is full
// already.  PACKED = 1: its fields lie back to back at their format's width
// (model/layout.py, docs/layout.md "Packed storage"); unpacking is wiring, and an
// all-ones compare where a narrow index stands for NULL.
module tni_unpack #(
    parameter REC    = 0,    // 0 two-BVH node, 1 triangle
    parameter PACKED = 0,    // storage: 0 full, 1 packed
    parameter EXP_W  = 8,    // the record's float format
    parameter MAN_W  = 23,
    parameter BITS   = 512   // the record's bits as stored (tni_rec_bits)
) (
    input  wire [BITS-1:0] s_rec,
    output wire [511:0]    m_rec
);

localparam W = EXP_W + MAN_W + 1;
`include "tni_layout.vh"
`include "tni_layout_unpack.vh"
localparam FULL = 32 * (REC == 0 ? TNI_TWO_NODE_WORDS : TNI_TRIANGLE_WORDS);
localparam NEED = REC == 0 ? tni_rec_bits(PACKED, TNI_TWO_NODE_WORDS, TNI_TWO_NODE_PK_FLOATS, TNI_TWO_NODE_PK_FIXED, W)
                           : tni_rec_bits(PACKED, TNI_TRIANGLE_WORDS, TNI_TRIANGLE_PK_FLOATS, TNI_TRIANGLE_PK_FIXED, W);

wire [511:0] rec;
generate
if (FULL != 512 || BITS != NEED || REC < 0 || REC > 1) begin : g_bad
    tni_unpack_BITS_must_be_the_records_stored_bits u_error ();
end
if (BITS < 512) begin : g_pad
    assign rec = {{(512 - BITS){1'b0}}, s_rec};
end else begin : g_whole
    assign rec = s_rec;
end
if (PACKED == 0) begin : g_full
    assign m_rec = rec;
end else if (REC == 0) begin : g_node
    assign m_rec = tni_unpack_two_node(rec);
end else begin : g_tri
    assign m_rec = tni_unpack_triangle(rec);
end
endgenerate

endmodule

`resetall
