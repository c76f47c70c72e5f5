// SPDX-License-Identifier: MIT
`resetall
`timescale 1ns / 1ps
`default_nettype none

// Read-only L1 cache, set associative, in order and non-blocking.
//
// A request looks up the tags as it arrives, and the outcome is registered
// (stage W, a cycle): a miss allocates its way (round-robin victim per set) and
// sends the line request to memory; a hit just records its way.  Requests then
// leave in arrival order from a pending queue of PEND entries: a hit reads the
// data array, a miss waits for its fill, writes it and forwards it.  Since
// fills are written in queue order, a hit always finds the line that its lookup
// saw, also when that line's fill was still on its way (hit under miss) or when
// a later miss has reused the way.  Misses to a line already allocated are
// hits, so a line is fetched once.
//
// At most MSHR misses are outstanding, and their fills wait in a FIFO of MSHR
// lines, so the cache always takes a memory response at once: responses on the
// shared, in-order memory port never wait for a stalled consumer of another
// cache (that would deadlock the TRV-IST loop).
//
// A record is REC_BITS wide and aligned; a line holds LINE_RECS records.
//
// A request with s_bypass set looks nothing up and fetches nothing: it keeps
// its place in the queue and comes out with m_data undefined.  A pipeline pass
// that needs no record (the single-pipeline TRV's POST pass) goes through so.
//
// OOO = 1 lets hits pass misses (hit under miss, answers out of order): a hit
// to a line that is there (no fill on its way to it: a count per line) reads
// the data array in stage W and waits in a small queue of its own (HITQ
// entries), and so does a bypass (its record zeros); only misses and hits to a
// line whose fill is on its way go through the pending queue, in order as
// above.  The output takes the pending queue's head when it is ready, else the
// hit queue's.  A hit reads in W, the cycle after its lookup, and a fill is
// written at least a cycle after the lookup that allocated its way, so no fill
// overwrites a line a hit has yet to read.  For requesters that match answers
// to requests by their user bits (the TRVs: a token carries its slot).
module tni_l1 #(
    parameter ADDR_W     = 32,   // byte address bits
    parameter REC_BITS   = 512,  // bits per record returned
    parameter LINE_RECS  = 1,    // records per line (power of two)
    parameter SETS       = 64,   // sets (power of two)
    parameter WAYS       = 4,    // ways (power of two)
    parameter PEND       = 64,   // pending requests (power of two): hides memory latency
    parameter MSHR       = 16,   // outstanding misses (power of two)
    parameter USER_W     = 1,    // request sideband, returned with the data
    parameter OOO        = 0,    // 1: hits pass misses (answers out of order)
    parameter HITQ       = 16,   // OOO: hits waiting for the output (power of two)
    parameter STALL_SEED = 0     // verification: random stalls on the output (tni_fifo)
) (
    input  wire                  clk,
    input  wire                  rst,
    /* verilator lint_off UNUSEDSIGNAL */
    input  wire [ADDR_W-1:0]     s_addr,     // the offset inside a record is not used
    /* verilator lint_on UNUSEDSIGNAL */
    input  wire [USER_W-1:0]     s_user,
    input  wire                  s_bypass,   // no lookup, no fetch (m_data undefined)
    input  wire                  s_valid,
    output wire                  s_ready,
    output wire [REC_BITS-1:0]   m_data,
    output wire [USER_W-1:0]     m_user,
    output wire                  m_valid,
    input  wire                  m_ready,
    // memory side: line requests, in-order line responses
    output wire [ADDR_W-1:0]     mem_req_addr,
    output wire                  mem_req_valid,
    input  wire                  mem_req_ready,
    input  wire [LINE_BITS-1:0]  mem_rsp_data,
    input  wire                  mem_rsp_valid,
    output wire                  mem_rsp_ready,
    output reg  [31:0]           cnt_hits,
    output reg  [31:0]           cnt_misses
);

localparam LINE_BITS = REC_BITS * LINE_RECS;
localparam RB  = $clog2(REC_BITS / 8);               // byte offset bits in a record
localparam LB  = $clog2(LINE_BITS / 8);              // byte offset bits in a line
localparam SB  = SETS > 1 ? $clog2(SETS) : 0;
localparam WB  = WAYS > 1 ? $clog2(WAYS) : 1;
localparam XB  = (SB > 0 ? SB : 1) + WB;           // line index {set, way}
localparam QB  = LINE_RECS > 1 ? $clog2(LINE_RECS) : 1;
localparam TW  = ADDR_W - LB - SB;                   // tag bits
localparam PW  = 1 + (SB > 0 ? SB : 1) + WB + QB + USER_W;   // pending entry

generate
if (OOO != 0 && OOO != 1) begin : g_bad_ooo
    tni_l1_OOO_must_be_0_or_1 u_error ();
end
if (HITQ < 2 || (HITQ & (HITQ - 1)) != 0) begin : g_bad_hitq
    tni_l1_HITQ_must_be_a_power_of_two_of_at_least_2 u_error ();
end
endgenerate

reg [(1<<XB)-1:0]   vld;
// OOO: fills on their way per line (a way may be allocated again before the fill
// of its last allocation is written: the line waits until the last one's is)
localparam CB = $clog2(MSHR) + 1;
reg [CB-1:0]        pcnt [0:(1<<XB)-1];
reg [WB-1:0]        victim [0:SETS-1];
reg [LINE_BITS-1:0] data  [0:(1<<XB)-1];

// ---- lookup -------------------------------------------------------------
wire [TW-1:0] tag = s_addr[ADDR_W-1 -: TW];
wire [(SB > 0 ? SB : 1)-1:0] set;
generate
if (SB > 0) begin : g_set
    assign set = s_addr[LB +: SB];
end else begin : g_noset
    assign set = 1'b0;
end
endgenerate
wire [QB-1:0] recsel;
generate
if (LINE_RECS > 1) begin : g_rec
    assign recsel = s_addr[RB +: QB];
end else begin : g_norec
    assign recsel = 1'b0;
end
endgenerate

// The tags: an array per way, indexed by the set, so that each lookup reads a
// SETS-deep array.  The lookup's outcome (hit or the victim way it allocates)
// is registered in stage W, and W writes the arrays (tags, valid bits, victim)
// and the pending and line-request queues: no array write waits for a compare.
// The lookup right behind a W that allocates in its set sees that allocation
// forwarded (the new tag in that way, the next victim).  A tag sits in at most
// one valid way of its set (a miss allocates only when no way holds it), so
// the hit way is the OR of the matching ways' numbers.
localparam SBW = SB > 0 ? SB : 1;
reg               w_valid;
reg               w_nofetch;   // a hit or a bypass: nothing to fetch
reg               w_alloc;     // a miss: takes way w_way of set w_set for w_tag
reg               w_count;     // a hit to count (not a bypass)
reg               w_fast;      // OOO: a hit to a line that is there, or a bypass: the hit queue
/* verilator lint_off UNUSEDSIGNAL */   // OOO = 0 has no hit queue
reg               w_byp;       // a bypass (OOO: its record is zeros, not a line it did not look up)
/* verilator lint_on UNUSEDSIGNAL */
reg [SBW-1:0]     w_set;
reg [WB-1:0]      w_way;
reg [QB-1:0]      w_rec;
reg [USER_W-1:0]  w_user;
reg [TW-1:0]      w_tag;
wire              w_ready;
wire              w_fire = w_valid && w_ready;
wire              w_write = w_fire && w_alloc;

wire          fw = w_valid && w_alloc && w_set == set;   // W allocates in this set
wire [WB-1:0] w_next = (w_way == WAYS[WB-1:0] - 1'b1) ? {WB{1'b0}} : w_way + 1'b1;
wire [WB-1:0] vict = fw ? w_next : victim[set];
wire [WAYS-1:0] way_hit;
reg  [WB-1:0] hit_way;
integer       w;
genvar        gw;
generate
for (gw = 0; gw < WAYS; gw = gw + 1) begin : g_way
    localparam [WB-1:0] WI = gw;
    reg [TW-1:0] tags [0:SETS-1];
    assign way_hit[gw] = fw && w_way == WI ? w_tag == tag : vld[{set, WI}] && tags[set] == tag;
    always @(posedge clk)
        if (w_write && w_way == WI) tags[w_set] <= w_tag;
end
endgenerate
wire hit = |way_hit;
// OOO: the hit line waits for its fill (allocated by W this cycle, or pending)
// (per way beside the compare, so that the wait adds an AND-OR after it, not a mux)
wire [WAYS-1:0] way_pend;
generate
for (gw = 0; gw < WAYS; gw = gw + 1) begin : g_pend
    localparam [WB-1:0] WI = gw;
    assign way_pend[gw] = fw && w_way == WI || pcnt[{set, WI}] != {CB{1'b0}};
end
endgenerate
wire hit_pend = OOO != 0 && |(way_hit & way_pend);
always @* begin
    hit_way = {WB{1'b0}};
    for (w = 0; w < WAYS; w = w + 1)
        if (way_hit[w]) hit_way = hit_way | w[WB-1:0];
end

// s_ready does not look at the address: a requester may then choose what to
// send from s_ready without a combinational loop through the tag compare
assign s_ready = !w_valid || w_ready;

always @(posedge clk) begin
    if (s_ready) begin
        w_valid <= s_valid;
        if (s_valid) begin
            w_nofetch <= hit || s_bypass;
            w_alloc   <= !hit && !s_bypass;
            w_count   <= hit && !s_bypass;
            w_fast    <= OOO != 0 && (s_bypass || hit && !hit_pend);
            w_byp     <= s_bypass;
            w_set     <= set;
            w_way     <= hit ? hit_way : vict;
            w_rec     <= recsel;
            w_user    <= s_user;
            w_tag     <= tag;
        end
    end
    if (rst) w_valid <= 1'b0;
end

// line requests leave through a small FIFO (the memory arbiter's ready depends
// on its valids)
wire pend_ready;
wire mq_ready;
/* verilator lint_off UNUSEDSIGNAL */
wire [2:0] mq_count;
/* verilator lint_on UNUSEDSIGNAL */
reg  [$clog2(MSHR):0] misses_out;    // issued and not yet handed out
wire miss_room = misses_out != MSHR[$clog2(MSHR):0];
wire hq_ready;
assign w_ready = w_fast ? hq_ready : pend_ready && (w_nofetch || (mq_ready && miss_room));
wire [ADDR_W-LB-1:0] w_line;
generate
if (SB > 0) begin : g_line
    assign w_line = {w_tag, w_set};
end else begin : g_line1
    assign w_line = w_tag;
end
endgenerate
tni_fifo #(.WIDTH(ADDR_W), .DEPTH(4)) u_mreq (
    .clk(clk), .rst(rst),
    .s_data({w_line, {LB{1'b0}}}),
    .s_valid(w_valid && !w_fast && w_alloc && pend_ready && miss_room),
    .s_ready(mq_ready),
    .m_data(mem_req_addr), .m_valid(mem_req_valid), .m_ready(mem_req_ready), .count(mq_count));

integer k;
always @(posedge clk) begin
    if (w_fire && w_count)
        cnt_hits <= cnt_hits + 1'b1;
    if (w_write) begin
        cnt_misses <= cnt_misses + 1'b1;
        vld[{w_set, w_way}] <= 1'b1;
        victim[w_set] <= w_next;
    end
    if (rst) begin
        vld        <= {(1<<XB){1'b0}};
        cnt_hits   <= 32'd0;
        cnt_misses <= 32'd0;
        for (k = 0; k < SETS; k = k + 1)
            victim[k] <= {WB{1'b0}};
    end
end

// ---- pending queue, in order ------------------------------------------
wire [PW-1:0] q_in = {w_nofetch, w_set, w_way, w_rec, w_user};
wire [PW-1:0] q_out;
wire          q_valid;
wire          q_ready;
/* verilator lint_off UNUSEDSIGNAL */
wire [$clog2(PEND):0] q_count;
/* verilator lint_on UNUSEDSIGNAL */

tni_fifo #(.WIDTH(PW), .DEPTH(PEND), .STALL_SEED(STALL_SEED)) u_pend (
    .clk(clk), .rst(rst),
    .s_data(q_in), .s_valid(w_valid && !w_fast && (w_nofetch || (mq_ready && miss_room))), .s_ready(pend_ready),
    .m_data(q_out), .m_valid(q_valid), .m_ready(q_ready), .count(q_count));

wire                         h_hit  = q_out[PW-1];
wire [(SB > 0 ? SB : 1)-1:0] h_set  = q_out[PW-2 -: (SB > 0 ? SB : 1)];
wire [WB-1:0]                h_way  = q_out[WB + QB + USER_W - 1 -: WB];
wire [QB-1:0]                h_rec  = q_out[QB + USER_W - 1 -: QB];
wire [USER_W-1:0]            h_user = q_out[USER_W-1:0];

// fills, in order, until their miss reaches the head (room for MSHR; a FIFO holds 2 or more)
wire [LINE_BITS-1:0] fill;
wire                 fill_valid;
/* verilator lint_off UNUSEDSIGNAL */
wire [$clog2(MSHR):0] fill_count;
/* verilator lint_on UNUSEDSIGNAL */
wire                 out_ready;
wire                 pend_out;      // the output takes the pending queue's head (OOO: not the hit queue's)
wire                 fill_pop = q_valid && !h_hit && fill_valid && out_ready && pend_out;
tni_fifo #(.WIDTH(LINE_BITS), .DEPTH(MSHR < 2 ? 2 : MSHR)) u_fill (
    .clk(clk), .rst(rst),
    .s_data(mem_rsp_data), .s_valid(mem_rsp_valid), .s_ready(mem_rsp_ready),
    .m_data(fill), .m_valid(fill_valid), .m_ready(fill_pop), .count(fill_count));

wire [LINE_BITS-1:0] line = h_hit ? data[{h_set, h_way}] : fill;
wire                 out_valid = q_valid && (h_hit || fill_valid);

// OOO: the hit queue, read from the data array in W
wire [REC_BITS+USER_W-1:0] hq_out;
wire                       hq_valid;
// the output takes the pending head when it is ready, unless it offered the hit
// queue's head last cycle and was refused (the valid/ready rule on u_out's input)
reg                        hq_held;
assign                     pend_out = !hq_held && (out_valid || !hq_valid);
generate
if (OOO != 0) begin : g_hq
    wire [LINE_BITS-1:0] w_line_data = data[{w_set, w_way}];
    /* verilator lint_off UNUSEDSIGNAL */
    wire [$clog2(HITQ):0] hq_count;
    /* verilator lint_on UNUSEDSIGNAL */
    tni_fifo #(.WIDTH(REC_BITS + USER_W), .DEPTH(HITQ)) u_hq (
        .clk(clk), .rst(rst),
        .s_data({w_byp ? {REC_BITS{1'b0}} : w_line_data[w_rec * REC_BITS +: REC_BITS], w_user}),
        .s_valid(w_valid && w_fast), .s_ready(hq_ready),
        .m_data(hq_out), .m_valid(hq_valid), .m_ready(out_ready && !pend_out), .count(hq_count));
end else begin : g_nohq
    assign hq_ready = 1'b0;
    assign hq_out   = {(REC_BITS + USER_W){1'b0}};
    assign hq_valid = 1'b0;
end
endgenerate

assign q_ready = out_valid && out_ready && pend_out;

// OOO: a line waits for its fill from its allocation to the write of the fill
// of its last allocation (a fill is written a cycle or more after the allocation)
integer pl;
always @(posedge clk) begin
    hq_held <= hq_valid && !pend_out && !out_ready;
    for (pl = 0; pl < (1 << XB); pl = pl + 1)
        if (OOO != 0 && (w_write && {w_set, w_way} == pl[XB-1:0]) != (fill_pop && {h_set, h_way} == pl[XB-1:0]))
            pcnt[pl] <= w_write && {w_set, w_way} == pl[XB-1:0] ? pcnt[pl] + 1'b1 : pcnt[pl] - 1'b1;
    if (rst) begin
        for (pl = 0; pl < (1 << XB); pl = pl + 1)
            pcnt[pl] <= {CB{1'b0}};
        hq_held <= 1'b0;
    end
end

always @(posedge clk) begin
    if (fill_pop)
        data[{h_set, h_way}] <= fill;
    misses_out <= misses_out + {{$clog2(MSHR){1'b0}}, w_write}
                             - {{$clog2(MSHR){1'b0}}, fill_pop};
    if (rst) misses_out <= 0;
end

// register the output: the data array read ends here
tni_skid #(.WIDTH(REC_BITS + USER_W)) u_out (
    .clk(clk), .rst(rst),
    .s_data(pend_out ? {line[h_rec * REC_BITS +: REC_BITS], h_user} : hq_out),
    .s_valid(out_valid || hq_valid), .s_ready(out_ready),
    .m_data({m_data, m_user}), .m_valid(m_valid), .m_ready(m_ready));

`ifdef TNI_CHECKS
// ---------------------------------------------------------------- checks
// All four streams keep the valid/ready rule; at most MSHR misses are out; the
// cache takes every memory response the cycle it comes (the header's promise,
// given a memory that answers only the lines asked for); the counters never wrap.
// Proven alone (F_TOP_TNI_L1, tb/formal; bounded: the induction would need the
// pending queue's contents, inside tni_fifo): against a memory that answers in
// request order with each record's address as its data, and requests that carry
// their address, a sequence number and the bypass bit in s_user, every request is
// answered once, in order, with the record memory holds at its address.
`ifdef F_TOP_TNI_L1
localparam F_TOP = 1;
`else
localparam F_TOP = 0;
`endif
wire f_reset_done;   // a reset was seen: the state is defined
tni_f_reset #(.PROOF(F_TOP)) f_r (.clk(clk), .rst(rst), .done(f_reset_done));
tni_stream_prop #(.WIDTH(ADDR_W + USER_W + 1), .ASSUME(F_TOP)) f_s (
    .clk(clk), .rst(rst), .data({s_addr, s_user, s_bypass}), .valid(s_valid), .ready(s_ready));
tni_stream_prop #(.WIDTH(REC_BITS + USER_W)) f_m (
    .clk(clk), .rst(rst), .data({m_data, m_user}), .valid(m_valid), .ready(m_ready));
tni_stream_prop #(.WIDTH(ADDR_W)) f_mq (
    .clk(clk), .rst(rst), .data(mem_req_addr), .valid(mem_req_valid), .ready(mem_req_ready));
tni_stream_prop #(.WIDTH(LINE_BITS), .ASSUME(F_TOP)) f_mr (
    .clk(clk), .rst(rst), .data(mem_rsp_data), .valid(mem_rsp_valid), .ready(mem_rsp_ready));
always @*
    if (f_reset_done && !rst) begin
        assert (misses_out <= MSHR);
        if (w_fire && w_count) assert (cnt_hits != 32'hFFFF_FFFF);
        if (w_write) assert (cnt_misses != 32'hFFFF_FFFF);
    end
// at the clock edge: a bench that drives mem_rsp_valid from the falling edge holds
// a beat's valid after its transfer until then, which a check of every change would
// take for a refused response
always @(posedge clk)
    if (f_reset_done && !rst && mem_rsp_valid) assert (mem_rsp_ready);
`ifdef F_TOP_TNI_L1
localparam F_BW = USER_W - ADDR_W - 1;   // sequence bits in s_user: {bypass, seq, addr}
wire [F_BW-1:0]   f_in, f_out;           // requests in, answers out
wire [7:0]        f_req, f_rsp;          // line requests and responses on the memory side
localparam F_Q = 8;                      // lines in flight the memory model keeps
reg  [ADDR_W-1:0] f_q [0:F_Q-1];         // the lines asked for, in memory's order
tni_f_beats #(.WIDTH(F_BW)) f_bi (.clk(clk), .rst(rst), .valid(s_valid), .ready(s_ready), .n(f_in));
tni_f_beats #(.WIDTH(F_BW)) f_bo (.clk(clk), .rst(rst), .valid(m_valid), .ready(m_ready), .n(f_out));
tni_f_beats #(.WIDTH(8)) f_bq (.clk(clk), .rst(rst), .valid(mem_req_valid), .ready(mem_req_ready), .n(f_req));
tni_f_beats #(.WIDTH(8)) f_br (.clk(clk), .rst(rst), .valid(mem_rsp_valid), .ready(mem_rsp_ready), .n(f_rsp));
always @(posedge clk)
    if (mem_req_valid && mem_req_ready) f_q[f_req % F_Q] <= mem_req_addr;
// memory's line: record k holds its own byte address
wire [LINE_BITS-1:0] f_line;
wire [ADDR_W-1:0]    f_rec_addr = {m_user[ADDR_W-1:RB], {RB{1'b0}}};
genvar fr;
for (fr = 0; fr < LINE_RECS; fr = fr + 1) begin : g_f_rec
    wire [ADDR_W-1:0] a = f_q[f_rsp % F_Q] + fr * (REC_BITS / 8);
    assign f_line[fr * REC_BITS +: REC_BITS] = {{(REC_BITS > ADDR_W ? REC_BITS - ADDR_W : 0){1'b0}}, a};
end
always @* begin
    if (s_valid) assume (s_user == {s_bypass, f_in, s_addr});
    if (mem_rsp_valid) assume (f_req - f_rsp <= 8'd4 && f_req != f_rsp && mem_rsp_data == f_line);
    if (f_reset_done && !rst && m_valid) begin
        if (OOO == 0) assert (m_user[ADDR_W +: F_BW] == f_out);   // in order
        if (!m_user[USER_W-1])
            assert (m_data == {{(REC_BITS > ADDR_W ? REC_BITS - ADDR_W : 0){1'b0}}, f_rec_addr});
    end
    if (f_reset_done && !rst) begin
        cover (misses_out == MSHR && m_valid);                   // every miss out, data leaving
        cover (cnt_misses == SETS * WAYS + 1 && cnt_hits == 2);  // a line replaced, hits
        cover (q_valid && !h_hit && !fill_valid && q_count > 1);   // a miss waits, more queued behind
        if (OOO != 0) cover (m_valid && q_valid && !h_hit && !fill_valid && !m_user[USER_W-1]
                             && m_user[ADDR_W +: F_BW] != f_out);   // a hit passes a waiting miss
    end
end
`endif
`endif

endmodule

`resetall
