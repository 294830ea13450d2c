#!/usr/bin/env python3
"""Writes the small seed corpora of the GNSS fuzz targets (tests/fuzz/corpus/fuzz_*).
Hand-made RINEX/UBX snippets in the formats of the real files, plus truncated and corrupted variants.
Run from this folder: ./make_gnss_corpus.py"""
import os, struct

def hl(content, label):
    return content[:60].ljust(60) + label + "\n"

def write(target, name, data):
    os.makedirs(f"corpus/{target}", exist_ok=True)
    mode = "wb" if isinstance(data, bytes) else "w"
    with open(f"corpus/{target}/{name}", mode) as f:
        f.write(data)

# ---------- RINEX 3 observation ----------
h3 = (hl("     3.04           OBSERVATION DATA    M", "RINEX VERSION / TYPE")
      + hl("SEED", "MARKER NAME")
      + hl("  3582105.2910   532589.7313  5232754.8054", "APPROX POSITION XYZ")
      + hl("G    4 C1C L1C D1C S1C", "SYS / # / OBS TYPES")
      + hl("R    4 C1C D1C L1C S1C", "SYS / # / OBS TYPES")
      + hl("C    8 C2I C7I D2I D7I L2I L7I S2I S7I", "SYS / # / OBS TYPES")
      + hl("  2 R01  1 R10 -7", "GLONASS SLOT / FRQ #")
      + hl("  2020     6    25     0     0    0.0000000     GPS", "TIME OF FIRST OBS")
      + hl("", "END OF HEADER"))
def val(v, lli=" "):
    return ("%14.3f" % v) + lli + " "
ep1 = ("> 2020 06 25 00 00  0.0000000  0  3\n"
       "G05" + val(22345678.123) + val(117428271.114, "1") + val(-1234.567) + val(45.0) + "\n"
       "R10" + val(21234567.891) + val(2534.1) + val(113000000.5) + val(41.25) + "\n"
       "C05" + val(40715949.461) + " " * 16 + val(-2.196) + " " * 16 + val(212018673.071) + " " * 16 + val(34.5) + "\n")
ep2 = ("> 2020 06 25 00 00 30.0000000  0  2\n"
       "G05" + val(22345700.001) + val(117428390.0) + val(-1234.0) + val(45.0) + "\n"
       "C05" + val(40715950.0) + "\n")
event = "> 2020 06 25 00 01  0.0000000  4  1\n" + hl("A COMMENT INSIDE THE DATA", "COMMENT")
v3 = h3 + ep1 + ep2
write("fuzz_rinex_obs", "v3_valid.rnx", v3)
write("fuzz_rinex_obs", "v3_event.rnx", v3 + event + ep2.replace("00 30.0", "01 00.0"))
write("fuzz_rinex_obs", "v3_truncated_epoch.rnx", h3 + ep1[: ep1.index("C05")])
write("fuzz_rinex_obs", "v3_truncated_header.rnx", h3[: len(h3) // 2])
write("fuzz_rinex_obs", "v3_bad_value.rnx", v3.replace("22345678.123", "2234x678.123"))
write("fuzz_rinex_obs", "v3_bad_epoch.rnx", v3.replace("> 2020 06 25 00 00 30", "> 2020 13 25 00 00 30"))
write("fuzz_rinex_obs", "v3_bad_count.rnx", v3.replace("0  3\n", "0999\n"))
write("fuzz_rinex_obs", "v3_crlf.rnx", v3.replace("\n", "\r\n"))
write("fuzz_rinex_obs", "empty.rnx", "")

# ---------- RINEX 2 observation ----------
h2 = (hl("     2.10           OBSERVATION DATA    G (GPS)", "RINEX VERSION / TYPE")
      + hl("SEED", "MARKER NAME")
      + hl(" -3976219.5082  3382372.5671  3652512.9849", "APPROX POSITION XYZ")
      + hl("     4    L1    C1    L2    P2", "# / TYPES OF OBSERV")
      + hl("  2005     4     2     0     0    0.0000000     GPS", "TIME OF FIRST OBS")
      + hl("", "END OF HEADER"))
sats = "".join("G%2d" % p for p in [3, 7, 8, 11, 19, 20, 24, 28, 1, 2, 4, 5, 6])
e2line = " 05  4  2  0  0  0.0000000  0 13" + sats[:36] + "\n" + " " * 32 + sats[36:] + "\n"
body = "".join(val(55923622.160 + i) + val(24767686.375 + i) + val(43647388.242, "4") + val(24767684.822, "4")[:-1] + "\n" for i in range(13))
v2 = h2 + e2line + body
write("fuzz_rinex_obs", "v2_valid.o", v2)
write("fuzz_rinex_obs", "v2_truncated.o", v2[: -200])
write("fuzz_rinex_obs", "v2_bad_sat.o", v2.replace("G 3", "X 3", 1))
write("fuzz_rinex_obs", "v2_offgrid.o", v2.replace(" 0  0  0.0000000  0 13", " 0 59 29.9960000  0 13"))

# ---------- RINEX navigation ----------
def n19(v):
    return "%19.12E" % v
def orbit(*vals, indent=4):
    return " " * indent + "".join(n19(v) for v in vals) + "\n"
nh3 = (hl("     3.04           N: GNSS NAV DATA    M: MIXED", "RINEX VERSION / TYPE")
       + hl("GPSA   4.6566E-09  1.4901E-08 -5.9605E-08 -1.1921E-07", "IONOSPHERIC CORR")
       + hl("GPSB   8.1920E+04  9.8304E+04 -6.5536E+04 -5.2429E+05", "IONOSPHERIC CORR")
       + hl("    18", "LEAP SECONDS")
       + hl("", "END OF HEADER"))
gps = ("G05 2020 06 25 00 00 00" + n19(-1.5e-4) + n19(-1.1e-12) + n19(0.0) + "\n"
       + orbit(61, 18.65, 4.0e-9, -1.83) + orbit(8.5e-7, 5.9e-3, 1.0e-5, 5153.6)
       + orbit(345600, 1.8e-9, 0.21, -1.4e-7) + orbit(0.96, 129.8, -2.77, -8.0e-9)
       + orbit(-6.9e-10, 1, 2111, 0) + orbit(2.0, 0, -1.1e-8, 61) + orbit(339000, 4))
gal = gps.replace("G05", "E03").replace(orbit(-6.9e-10, 1, 2111, 0), orbit(-6.9e-10, 517, 2111, 0)).replace("5153.6", "5440.6")
bds = ("C05 2020 06 24 22 00 00" + n19(-5.154609680176e-04) + n19(-6.708e-11) + n19(0) + "\n"
       + orbit(1, -414.3, -3.1e-9, -1.10) + orbit(-1.37e-5, 3.83e-4, -1.18e-5, 6493.38)
       + orbit(338400, -6.1e-8, 2.6976, 6.1e-8) + orbit(0.11363, 354.98, -1.027, 4.1e-9)
       + orbit(1.0e-10, 0, 755, 0) + orbit(2.0, 0, -2.2e-9, -1.8e-9) + orbit(338400, 0))
glo = ("R10 2020 06 25 00 15 00" + n19(-3.1e-5) + n19(0) + n19(345600) + "\n"
       + orbit(-12000.5, -1.5, 0, 0) + orbit(15000.25, 2.1, 1e-9, -7) + orbit(16000.0, -2.0, 0, 0))
sbas = ("S23 2020 06 25 00 01 04" + n19(0) + n19(0) + n19(345664) + "\n"
        + orbit(40000, 0, 0, 0) + orbit(0, 0, 0, 0) + orbit(0, 0, 0, 0))
nav3 = nh3 + gps + gal + bds + glo + sbas
write("fuzz_rinex_nav", "v3_mixed.rnx", nav3)
write("fuzz_rinex_nav", "v3_truncated.rnx", nav3[: len(nh3) + len(gps) + 200])
write("fuzz_rinex_nav", "v3_bad_field.rnx", nav3.replace("5.153600000000E+03", "5.15360000#000E+03"))
write("fuzz_rinex_nav", "v3_bad_sqrta.rnx", nav3.replace("5.153600000000E+03", "5.153600000000E+01"))
write("fuzz_rinex_nav", "v3_unknown_system.rnx", nh3 + gps.replace("G05", "X05"))
write("fuzz_rinex_nav", "v3_header_only.rnx", nh3)
nh2 = (hl("     2.10           N: GPS NAV DATA", "RINEX VERSION / TYPE")
       + hl("    1.1180D-08  1.4900D-08 -5.9600D-08 -5.9600D-08", "ION ALPHA")
       + hl("    8.8060D+04  1.6380D+04 -1.9660D+05 -1.3110D+05", "ION BETA")
       + hl("    13", "LEAP SECONDS") + hl("", "END OF HEADER"))
g2 = (" 1 05  4  2  2  0  0.0" + n19(3.966e-4) + n19(1.7e-12) + n19(0) + "\n"
      + orbit(140, -52.2, 4.0e-9, 2.87, indent=3) + orbit(-2.67e-6, 5.95e-3, 4.17e-6, 5153.63, indent=3)
      + orbit(525600, 1.06e-7, -2.49, -9.3e-8, indent=3) + orbit(0.95, 246.4, -1.8, -8.0e-9, indent=3)
      + orbit(-2.2e-10, 1, 1316, 0, indent=3) + orbit(2.0, 0, -3.7e-9, 140, indent=3) + orbit(518400, 4, indent=3))
g2 = g2.replace("E", "D")
nav2 = nh2 + g2
write("fuzz_rinex_nav", "v2_gps.n", nav2)
write("fuzz_rinex_nav", "v2_truncated.n", nav2[:-150])
gh2 = hl("     2.10           GLONASS NAV DATA", "RINEX VERSION / TYPE").replace("GLONASS NAV DATA    ", "G                   ", 1)
gh2 = hl("     2.10           G", "RINEX VERSION / TYPE") + hl("", "END OF HEADER")
r2 = (" 3 05  4  2  0 15  0.0" + n19(3.1e-5) + n19(0) + n19(518400) + "\n"
      + orbit(-12000.5, -1.5, 0, 0, indent=3) + orbit(15000.25, 2.1, 1e-9, 5, indent=3) + orbit(16000.0, -2.0, 0, 0, indent=3))
write("fuzz_rinex_nav", "v2_glonass.g", gh2 + r2.replace("E", "D"))

# ---------- UBX ----------
def ubx(cls, mid, payload):
    body = bytes([cls, mid]) + struct.pack("<H", len(payload)) + payload
    a = b = 0
    for x in body:
        a = (a + x) & 0xFF
        b = (b + a) & 0xFF
    return b"\xb5\x62" + body + bytes([a, b])
def meas(pr, cp, do, gnss, sv, sig, freq, lock, cno, trk):
    return struct.pack("<ddfBBBBHBBBBBB", pr, cp, do, gnss, sv, sig, freq, lock, cno, 3, 2, 4, trk, 0)
ms = [meas(21431659.961, 112624126.092, 366.011, 0, 11, 0, 0, 64500, 43, 7),
      meas(20000000.5, 106000000.25, -1200.5, 6, 10, 0, 0, 1000, 38, 3),
      meas(38000000.0, 0.0, 10.0, 3, 60, 0, 0, 0, 30, 1),
      meas(23000000.0, 0.0, 50.0, 2, 3, 1, 0, 200, 40, 1)]
rawx = struct.pack("<dHbBBB2x", 223793.0, 2327, 18, len(ms), 1, 1) + b"".join(ms)
f1 = ubx(0x02, 0x15, rawx)
f2 = ubx(0x02, 0x15, struct.pack("<dHbBBB2x", 223794.0, 2327, 18, len(ms), 1, 1) + b"".join(ms))
other = ubx(0x01, 0x07, bytes(92))
write("fuzz_ubx_rawx", "rawx_two_epochs.ubx", f1 + other + f2)
write("fuzz_ubx_rawx", "rawx_truncated.ubx", f1[: len(f1) // 2])
bad = bytearray(f1); bad[40] ^= 0x55
write("fuzz_ubx_rawx", "rawx_bad_checksum.ubx", bytes(bad) + f2)
wrong_n = struct.pack("<dHbBBB2x", 1.0, 2327, 18, 9, 1, 1) + b"".join(ms)
write("fuzz_ubx_rawx", "rawx_wrong_count.ubx", ubx(0x02, 0x15, wrong_n))
write("fuzz_ubx_rawx", "garbage_then_frame.ubx", b"\x00\xb5\x00\xb5\xb5junk" + f1)
write("fuzz_ubx_rawx", "huge_length.ubx", b"\xb5\x62\x02\x15\xff\xff" + bytes(16))
write("fuzz_ubx_rawx", "empty.ubx", b"")
