// SPDX-License-Identifier: MIT
`resetall
`timescale 1ns / 1ps
`default_nettype none

// Round-robin stream arbiter, N inputs to one output.  The grant rotates past
// the last winner, so every waiting input is served within N transfers.  The
// output carries the winner's index; the choice depends on the valids only.
// FIRST (a mask of inputs, 0 by default) makes a priority class: a waiting
// input whose bit is set is granted before every input whose bit is clear,
// round robin inside each class (the others wait while the class has work:
// no bound on their wait).
// HOLD = 1 keeps a grant that m_ready refused until its transfer, so the output
// follows the valid/ready rule (valid and data held until the transfer) when
// its inputs do.  HOLD = 0 chooses afresh every cycle: only for arbitrating
// over readies (tni_top's ray distributor), where the rule does not apply.
module tni_arb #(
    parameter N     = 2,   // inputs (>= 1)
    parameter WIDTH = 32,  // payload bits per input
    parameter HOLD  = 1,   // 1: a refused grant holds until its transfer
    parameter FIRST = 0    // inputs served first (bit i: input i)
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
if (N < 32 && (FIRST >> N) != 0) begin : g_bad_first
    tni_arb_FIRST_must_name_inputs u_error ();
end
endgenerate
integer       i;
reg  [IW:0]   c;      // last + i, wrapped to an input (IW + 1 bits: no modulo)

integer       pass;   // 0: the FIRST class, 1: every input
wire [N-1:0]  fm;     // the FIRST class, a bit per input
genvar        gf;
generate
for (gf = 0; gf < N; gf = gf + 1) begin : g_first
    assign fm[gf] = ((FIRST >> gf) & 1) != 0;
end
endgenerate

always @* begin
    pick  = {IW{1'b0}};
    found = 1'b0;
    for (pass = (FIRST == 0 ? 1 : 0); pass < 2; pass = pass + 1)
        for (i = 1; i <= N; i = i + 1) begin
            c = {1'b0, last} + i[IW:0];
            if (c >= N[IW:0])
                c = c - N[IW:0];
            if (!found && s_valid[c[IW-1:0]] && (pass == 1 || fm[c[IW-1:0]])) begin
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

`ifdef TNI_CHECKS
// ---------------------------------------------------------------- checks
// A transfer on the output is one on the granted input and on no other.  With
// HOLD = 1 every stream keeps the valid/ready rule.  Proven alone
// (F_TOP_TNI_ARB, tb/formal; HOLD = 1): with each input's beats numbered,
// every beat leaves once, in its input's order, with its input's index, and
// an input that waits is served within N transfers (at most N - 1 to others).
`ifdef F_TOP_TNI_ARB
localparam F_TOP = 1;
`else
localparam F_TOP = 0;
`endif
wire f_reset_done;   // a reset was seen: the state is defined
tni_f_reset #(.PROOF(F_TOP)) f_r (.clk(clk), .rst(rst), .done(f_reset_done));
always @* begin
    assert ($onehot0(s_ready));   // one input at a time
    assert (s_ready == ((m_valid && m_ready) ? ({{(N-1){1'b0}}, 1'b1} << m_index) : {N{1'b0}}));
    if (m_valid) assert (s_valid[m_index]);
    // a fresh grant goes to the FIRST class while one of it waits
    if (m_valid && !keep && (s_valid & fm) != {N{1'b0}}) assert (fm[m_index]);
    if (f_reset_done && !rst)   // they name inputs
        assert ({1'b0, last} < N[IW:0] && (!locked || {1'b0, held} < N[IW:0]));
end
genvar fi;
generate
if (HOLD != 0) begin : g_f_rule
    tni_stream_prop #(.WIDTH(WIDTH + IW)) f_m (
        .clk(clk), .rst(rst), .data({m_index, m_data}), .valid(m_valid), .ready(m_ready));
    for (fi = 0; fi < N; fi = fi + 1) begin : g_in
        tni_stream_prop #(.WIDTH(WIDTH), .ASSUME(F_TOP)) f_s (
            .clk(clk), .rst(rst), .data(s_data[fi * WIDTH +: WIDTH]), .valid(s_valid[fi]),
            .ready(s_ready[fi]));
    end
end
endgenerate
`ifdef F_TOP_TNI_ARB
// inputs strictly between the last winner and the held grant
wire [IW:0] f_ahead_held = held > last ? {1'b0, held} - {1'b0, last} - 1'b1
                                       : {1'b0, held} + N[IW:0] - {1'b0, last} - 1'b1;
// HOLD = 0 arbitrates over readies (no rule): only the routing checks above apply
for (fi = 0; fi < N && HOLD != 0; fi = fi + 1) begin : g_f_in
    wire [WIDTH-1:0] f_in, f_out;   // input fi's beats in and out: its beat k carries k
    reg  [IW:0]      f_wait;        // transfers to others while fi waits
    // inputs strictly between the last winner and fi, in the rotation: served first
    localparam [IW:0] F_I = fi;
    wire [IW:0]      f_ahead = F_I > {1'b0, last} ? F_I - {1'b0, last} - 1'b1
                                                  : F_I + N[IW:0] - {1'b0, last} - 1'b1;
    tni_f_beats #(.WIDTH(WIDTH)) f_bi (.clk(clk), .rst(rst), .valid(s_valid[fi]), .ready(s_ready[fi]),
        .n(f_in));
    tni_f_beats #(.WIDTH(WIDTH)) f_bo (.clk(clk), .rst(rst), .valid(m_valid && m_index == fi),
        .ready(m_ready), .n(f_out));
    initial f_wait = 0;
    always @(posedge clk) begin
        f_wait <= (s_valid[fi] && !s_ready[fi]) ? f_wait + (m_valid && m_ready) : {(IW+1){1'b0}};
        if (rst) f_wait <= 0;
    end
    always @* begin
        if (s_valid[fi]) assume (s_data[fi * WIDTH +: WIDTH] == f_in);
        if (f_reset_done && !rst) begin
            assert (f_in == f_out);
            if (m_valid && m_index == fi) assert (m_data == f_out);
            if (FIRST == 0) begin   // one class: every wait is bounded
                if (s_valid[fi]) assert (f_wait + f_ahead <= N - 1);
                // a grant held while fi already waited went to an input ahead of fi
                if (locked && s_valid[fi] && held != fi && f_wait != 0) assert (f_ahead > f_ahead_held);
                assert (f_wait <= N - 1);
                cover (f_wait == N - 1 && s_valid[fi]);   // waited the longest it may
            end else if (((FIRST >> fi) & 1) == 0) begin
                // outside the class (written as the constant, not fm[fi]: with the
                // wire, yosys 0.23 reports this cover unreached)
                cover (f_wait == N && s_valid[fi]);       // passed by more than a rotation
            end
        end
    end
end
`endif
`endif

endmodule

`resetall
