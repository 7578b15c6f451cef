//
// A testbench for the K1801VM2 gate-level model (../shared/vm2-model, used in place) that
// answers the HALT-mode address space, so that a program runs on into HALT mode and back.
// Written for this project (tools/vm2-halt.py drives it); its bus handshake is the one of
// the model's own testbench (tb/tb2.v, (c) 1801BM1, CC BY 3.0): RPLY 2 ns after DIN or
// DOUT, released a clock after the strobe ends, so USER-space accesses cost what they do
// there and the figures of tools/vm2-timing.py hold here.
//
// Address spaces (the chip drives SEL with the address of a HALT-space cycle, the VM2's
// psw[8] ^ io_alt, and with DIN of an addressless read):
//   USER  000000-037777 RAM (+MEM=FILE, 8192 words of hex)
//         177560 177564 177566 console registers (reads: 200, ready|ie, 0); a write of
//         177566 prints "tty cyc=N: VALUE"
//         177714 a write prints "MARK VALUE cyc=N"
//         177710 a write asserts the HALT line (it drops at the next HALT-space cycle)
//         177676 a write ends the run ("END cyc=N")
//         anything else: no RPLY (the chip's bus timeout)
//   HALT  140000-177777 RAM (+HMEM=FILE, 8192 words of hex; word 0 is 140000) except
//         177714 (a write prints "HMARK VALUE cyc=N") and 177676 (a write ends the run);
//         000000-137777: no RPLY
//   The addressless read (SEL with DIN, no SYNC) returns +SEL=OCTAL (default 140000): the
//   start-up register, whose high byte is the HALT vector base.
// +TRACE prints every bus cycle: "BUS cyc=N R|W U|H ADDR DATA" (the cycle of the strobe's
// end) and "SEL cyc=N VALUE" for the addressless read. +LIMIT=N stops after N clk_f1.
//
`include "config.v"

module vm2_halt_tb();
integer cyc, limit, k;
reg trace;
reg [1023:0] memfile;
reg [15:0] umem [0:8191];
reg [15:0] hmem [0:8191];
reg [15:0] selreg;

reg clk, clk_f1;
reg dclo, aclo, halt_n, virq_n, ar_n, rply_n;
tri1 [15:0] ad_n;
tri1 din_n, dout_n, wtbt_n, sync_n;
wire sel_n, iako_n, init_n, clko, dmgo_n, wrq_n;

reg [15:0] drive;       // the word the board puts on the bus (true polarity)
reg        drive_oe;
assign ad_n = drive_oe ? ~drive : 16'hZZZZ;

reg [15:0] addr;        // latched at the address phase
reg        hsp;         // this cycle is in HALT space
reg        ours;        // somebody answers it
reg        tx_rdy, tx_ie, rx_ie;

initial begin
   cyc = 0;
   trace = $test$plusargs("TRACE");
   if (!$value$plusargs("LIMIT=%d", limit)) limit = 400000;
   if (!$value$plusargs("SEL=%o", selreg)) selreg = 16'o140000;
   for (k = 0; k < 8192; k = k + 1) begin umem[k] = 0; hmem[k] = 0; end
   if ($value$plusargs("MEM=%s", memfile)) $readmemh(memfile, umem);
   else begin $display("no +MEM=FILE given"); $finish; end
   if ($value$plusargs("HMEM=%s", memfile)) $readmemh(memfile, hmem);
end

always @(posedge clk_f1) begin
   cyc = cyc + 1;
   if (cyc >= limit) begin $display("LIMIT cyc=%0d", cyc); $finish; end
end

// The user-space word that answers at addr (RAM or a register); ours says whether any.
function [15:0] user_read(input [15:0] a);
   begin
      if (a < 16'o040000) user_read = umem[a[13:1]];
      else if (a == 16'o177560) user_read = 16'o000200 | (rx_ie << 6);
      else if (a == 16'o177564) user_read = (tx_rdy << 7) | (tx_ie << 6);
      else user_read = 16'o000000;
   end
endfunction

function user_ours(input [15:0] a);
   user_ours = a < 16'o040000 || a == 16'o177560 || a == 16'o177564 || a == 16'o177566
            || a == 16'o177714 || a == 16'o177710 || a == 16'o177676;
endfunction

function halt_ours(input [15:0] a);
   halt_ours = a >= 16'o140000;
endfunction

// Address phase.
always @(negedge sync_n) begin
   ar_n = 1'b0;
   rply_n = 1'b1;
   addr = ~ad_n;
   hsp = ~sel_n;
   ours = hsp ? halt_ours(~ad_n) : user_ours(~ad_n);
   // The HALT line is a request: the chip takes it and the board drops it at the first
   // HALT-space cycle (the vector read).
   if (hsp) halt_n = 1'b1;
end
always @(posedge sync_n) ar_n = 1'b1;

// Data read: the word goes on the bus with RPLY.
always @(negedge din_n) begin
   ar_n = 1'b1;
   if (~sync_n) begin
      if (ours) begin
         drive = hsp ? (addr == 16'o177714 || addr == 16'o177676 ? 16'o0 : hmem[addr[13:1]])
                     : user_read(addr);
         #2
         drive_oe = 1'b1;
         rply_n = 1'b0;
      end
   end else begin
      // No SYNC: an addressless read (SEL) or an interrupt vector read (IAKO).
      #1
      if (~sel_n) begin
         drive = selreg;
         drive_oe = 1'b1;
         if (trace) $display("SEL cyc=%0d %06o", cyc, selreg);
      end
   end
end

always @(negedge iako_n) begin
   if (~din_n && ~virq_n) begin
      drive = 16'o000064;
      drive_oe = 1'b1;
      @(negedge clk);
      #2
      virq_n = 1'b1;
      rply_n = 1'b0;
   end
end

// Data write: RPLY at once; the word is stored when DOUT ends.
always @(negedge dout_n) begin
   ar_n = 1'b1;
   if (ours) begin
      #2
      rply_n = 1'b0;
   end
end

always @(posedge dout_n) begin
   if (~sync_n && ours) write_word(~ad_n, ~wtbt_n);
end

task write_word(input [15:0] d, input byte_);
   begin
      if (trace) $display("BUS cyc=%0d W %s %06o %06o%s", cyc, hsp ? "H" : "U", addr, d, byte_ ? " B" : "");
      if (hsp) begin
         if (addr == 16'o177714) $display("HMARK %06o cyc=%0d", d, cyc);
         else if (addr == 16'o177676) begin $display("END cyc=%0d", cyc); $finish; end
         else if (byte_) begin
            if (addr[0]) hmem[addr[13:1]][15:8] = d[15:8]; else hmem[addr[13:1]][7:0] = d[7:0];
         end else hmem[addr[13:1]] = d;
      end else if (addr < 16'o040000) begin
         if (byte_) begin
            if (addr[0]) umem[addr[13:1]][15:8] = d[15:8]; else umem[addr[13:1]][7:0] = d[7:0];
         end else umem[addr[13:1]] = d;
      end else begin
         if (addr == 16'o177714) $display("MARK %06o cyc=%0d", d, cyc);
         if (addr == 16'o177710) halt_n = 1'b0;
         if (addr == 16'o177676) begin $display("END cyc=%0d", cyc); $finish; end
         if (addr == 16'o177560) rx_ie = d[6];
         if (addr == 16'o177564) begin
            tx_ie = d[6];
            virq_n = ~(tx_rdy & tx_ie);
         end
         if (addr == 16'o177566) begin
            tx_rdy = 1'b0;
            virq_n = 1'b1;
            $display("tty cyc=%0d: %06o", cyc, d);
         end
      end
   end
endtask

always @(posedge din_n) begin
   if (trace && ~sync_n && ours)
      $display("BUS cyc=%0d R %s %06o %06o", cyc, hsp ? "H" : "U", addr, drive);
end

// The strobe ends: the board lets go of the bus and RPLY a clock later.
always @(posedge din_n or posedge dout_n) begin
   @(negedge clk);
   @(posedge clk);
   #2
   drive_oe = 1'b0;
   rply_n = 1'b1;
end

// The console transmitter: busy for 256 clk after a write.
always @(negedge tx_rdy) begin
   for (k = 0; k < 256; k = k + 1) begin
      @(negedge clk);
      @(posedge clk);
   end
   tx_rdy = 1'b1;
   if (tx_ie) virq_n = 1'b0;
end

always @(negedge init_n) begin
   tx_ie = 0;
   rx_ie = 0;
   tx_rdy = 1;
   virq_n = 1;
end

// Clock: clk_f1 is clk / 2, as in tb2.v.
initial begin
   clk_f1 = 1;
   clk = 0;
   forever begin
      clk = 0;
      clk_f1 = 0;
      #(`SIM_CONFIG_CLOCK_HPERIOD);
      clk = 1;
      #(`SIM_CONFIG_CLOCK_HPERIOD);
      clk = 0;
      clk_f1 = 1;
      #(`SIM_CONFIG_CLOCK_HPERIOD);
      clk = 1;
      #(`SIM_CONFIG_CLOCK_HPERIOD);
   end
end

// Start-up, as tb2.v: DCLO, then ACLO released.
initial begin
   tx_ie = 0; rx_ie = 0; tx_rdy = 1;
   ar_n = 1; dclo = 0; aclo = 0; virq_n = 1; halt_n = 1;
   drive = 0; drive_oe = 0; rply_n = 1;
   repeat (4) @(negedge clk);
   dclo = 1;
   repeat (8) @(negedge clk);
   #1
   aclo = 1;
end

vm2 cpu(
   .pin_clk_p(clk_f1),
   .pin_clk_n(~clk_f1),
   .pin_init_n(init_n),
   .pin_dclo_n(dclo),
   .pin_aclo_n(aclo),
   .pin_halt_n(halt_n),
   .pin_evnt_n(1'b1),
   .pin_virq_n(virq_n),
   .pin_ar_n(ar_n),
   .pin_dmr_n(1'b1),
   .pin_sack_n(1'b1),
   .pin_rply_n(rply_n),
   .pin_waki_n(1'b0),
   .pin_wrq_n(wrq_n),
   .pin_clko(clko),
   .pin_dmgo_n(dmgo_n),
   .pin_ad_n(ad_n),
   .pin_sel_n(sel_n),
   .pin_sync_n(sync_n),
   .pin_wtbt_n(wtbt_n),
   .pin_dout_n(dout_n),
   .pin_din_n(din_n),
   .pin_iako_n(iako_n)
);
endmodule
