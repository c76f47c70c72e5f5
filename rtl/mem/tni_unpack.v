// SPDX-License-Identifier: MIT
`resetall
`timescale 1ns / 1ps
`default_nettype none

// A memory record as its L1 returns it -> the record's full layout, the one the
// datapaths read (tni_layout.vh word offsets).  PACKED = 0: the record is full
// already.  PACKED = 1: its fields lie back to back at their format's width
// (model/layout.py, docs/layout.md "Packed storage"); unpacking is wiring, and an
// all-ones compare where a narrow index stands for NULL.  A quantized node
// (REC 2) is stored packed only.
module tni_unpack #(
    parameter REC    = 0,    // 0 two-BVH node, 1 triangle, 2 quantized two-BVH node
    parameter PACKED = 0,    // storage: 0 full, 1 packed
    parameter EXP_W  = 8,    // the record's float format
    parameter MAN_W  = 23,
    parameter QK     = 8,    // a quantized node's count bits
    parameter BITS   = 512   // the record's bits as stored (tni_rec_bits)
) (
    input  wire [BITS-1:0] s_rec,
    output wire [511:0]    m_rec
);

localparam W = EXP_W + MAN_W + 1;
`include "tni_layout.vh"
`include "tni_layout_unpack.vh"
localparam FULL = 32 * (REC == 0 ? TNI_TWO_NODE_WORDS : REC == 1 ? TNI_TRIANGLE_WORDS : TNI_QUANT_NODE_WORDS);
localparam NEED = REC == 0 ? tni_two_node_bits(PACKED, EXP_W + MAN_W + 1)     // (not W: yosys 0.23)
                : REC == 1 ? tni_triangle_bits(PACKED, EXP_W + MAN_W + 1)
                           : tni_quant_node_bits(PACKED, EXP_W + MAN_W + 1, QK);

wire [511:0] rec;
generate
if (FULL != 512 || BITS != NEED || REC < 0 || REC > 2 || (REC == 2 && PACKED != 1)) begin : g_bad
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
end else if (REC == 1) begin : g_tri
    assign m_rec = tni_unpack_triangle(rec);
end else begin : g_quant
    assign m_rec = tni_unpack_quant_node(rec);
end
endgenerate

endmodule

`resetall
