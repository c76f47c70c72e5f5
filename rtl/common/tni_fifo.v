// SPDX-License-Identifier: MIT
`resetall
`timescale 1ns / 1ps
`default_nettype none

// Synchronous FIFO, valid/ready on both sides, DEPTH a power of two.  The
// output reads the storage array directly (first-word fall-through).
//
// STALL_SEED != 0 is a verification aid: an LFSR seeded with it hides the
// output for roughly STALL_PCT percent of the cycles, so that every stream
// built on this FIFO sees random stalls in simulation.  Leave it 0 for
// synthesis; the logic is then absent.
module tni_fifo #(
    parameter WIDTH      = 32,  // payload bits
    parameter DEPTH      = 4,   // entries, a power of two >= 2
    parameter STALL_SEED = 0,   // 0: no stalls (synthesis); else LFSR seed
    parameter STALL_PCT  = 25   // stall probability in percent when STALL_SEED != 0
) (
    input  wire             clk,
    input  wire             rst,
    input  wire [WIDTH-1:0] s_data,
    input  wire             s_valid,
    output wire             s_ready,
    output wire [WIDTH-1:0] m_data,
    output wire             m_valid,
    input  wire             m_ready,
    output wire [$clog2(DEPTH):0] count
);

localparam AW = $clog2(DEPTH);

generate
if (DEPTH < 2 || (DEPTH & (DEPTH - 1)) != 0) begin : g_bad_depth
    tni_fifo_DEPTH_must_be_a_power_of_two_at_least_2 u_error ();
end
endgenerate

reg [WIDTH-1:0] mem [0:DEPTH-1];
reg [AW:0]      wr_ptr, rd_ptr;

wire empty = wr_ptr == rd_ptr;
wire full  = (wr_ptr[AW-1:0] == rd_ptr[AW-1:0]) && (wr_ptr[AW] != rd_ptr[AW]);
wire hide;

assign s_ready = !full;
assign m_valid = !empty && !hide;
assign m_data  = mem[rd_ptr[AW-1:0]];
assign count   = wr_ptr - rd_ptr;

always @(posedge clk) begin
    if (s_valid && !full) begin
        mem[wr_ptr[AW-1:0]] <= s_data;
        wr_ptr <= wr_ptr + 1'b1;
    end
    if (m_valid && m_ready)
        rd_ptr <= rd_ptr + 1'b1;
    if (rst) begin
        wr_ptr <= 0;
        rd_ptr <= 0;
    end
end

generate
if (STALL_SEED == 0) begin : g_nostall
    assign hide = 1'b0;
end else begin : g_stall
    // 16-bit Galois LFSR (taps 16, 15, 13, 4); a stall decision per cycle.  A
    // beat already shown and refused stays shown (the valid/ready rule).
    reg [15:0] lfsr;
    reg        shown;
    always @(posedge clk) begin
        lfsr  <= {1'b0, lfsr[15:1]} ^ (lfsr[0] ? 16'hB400 : 16'h0000);
        shown <= m_valid && !m_ready;
        if (rst) begin
            lfsr  <= STALL_SEED[15:0] | 16'h0001;
            shown <= 1'b0;
        end
    end
    assign hide = !shown && ({24'd0, lfsr[7:0]} * 100) < (STALL_PCT * 256);
end
endgenerate

`ifdef TNI_CHECKS
// ---------------------------------------------------------------- checks
// Both streams keep the valid/ready rule; the FIFO never holds more than
// DEPTH.  Proven alone (F_TOP_TNI_FIFO, tb/formal): with the input's beats
// numbered, entry k from the head holds beat out + k, so every beat leaves
// once, in order, under any stalls (the LFSR's included).
`ifdef F_TOP_TNI_FIFO
localparam F_TOP = 1;
`else
localparam F_TOP = 0;
`endif
wire f_reset_done;   // a reset was seen: the state is defined
tni_f_pass #(.WIDTH(WIDTH), .PROOF(F_TOP)) f_io (
    .clk(clk), .rst(rst), .s_data(s_data), .s_valid(s_valid), .s_ready(s_ready),
    .m_data(m_data), .m_valid(m_valid), .m_ready(m_ready), .done(f_reset_done));
always @*
    if (f_reset_done && !rst)
        assert (count <= DEPTH);
`ifdef F_TOP_TNI_FIFO
wire [WIDTH-1:0] f_in, f_out;   // beats in and out: the input's beat k carries k
tni_f_beats #(.WIDTH(WIDTH)) f_bi (.clk(clk), .rst(rst), .valid(s_valid), .ready(s_ready), .n(f_in));
tni_f_beats #(.WIDTH(WIDTH)) f_bo (.clk(clk), .rst(rst), .valid(m_valid), .ready(m_ready), .n(f_out));
genvar fk;
for (fk = 0; fk < DEPTH; fk = fk + 1) begin : g_f_entry
    wire [AW-1:0] at = rd_ptr[AW-1:0] + fk[AW-1:0];
    always @*
        if (f_reset_done && !rst && fk < count)
            assert (mem[at] == f_out + fk[WIDTH-1:0]);
end
always @* begin
    if (s_valid) assume (s_data == f_in);
    if (f_reset_done && !rst) begin
        assert (f_in - f_out == count[WIDTH-1:0]);
        cover (full && m_valid && m_ready && s_valid);   // full, one in as one leaves
        cover (f_out == DEPTH + 1);                      // the pointers wrapped
    end
end
`endif
`endif

endmodule

`resetall
