#include "estimator/gnss/ubx_rawx.h"

#include <cmath>
#include <cstdio>
#include <cstring>
#include <vector>

namespace skygvins::gnss {
namespace {

constexpr uint8_t kSync1 = 0xB5, kSync2 = 0x62;
constexpr uint8_t kClassRxm = 0x02, kIdRawx = 0x15;
constexpr size_t kMaxPayload = 16 + 32 * 255;

template <typename T>
T Get(const uint8_t* p) {
  T v;
  std::memcpy(&v, p, sizeof(T));  // UBX is little-endian, as every target we build for
  return v;
}

bool SignalCode(int gnss_id, int sig_id, char* band, char* attr) {
  auto set = [&](char b, char a) {
    *band = b;
    *attr = a;
    return true;
  };
  switch (gnss_id) {
    case 0:  // GPS
      if (sig_id == 0) return set('1', 'C');
      if (sig_id == 3) return set('2', 'L');
      if (sig_id == 4) return set('2', 'S');
      if (sig_id == 6) return set('5', 'I');
      if (sig_id == 7) return set('5', 'Q');
      return false;
    case 1: return sig_id == 0 && set('1', 'C');  // SBAS
    case 2:  // Galileo
      if (sig_id == 0) return set('1', 'C');
      if (sig_id == 1) return set('1', 'B');
      if (sig_id == 3) return set('5', 'I');
      if (sig_id == 4) return set('5', 'Q');
      if (sig_id == 5) return set('7', 'I');
      if (sig_id == 6) return set('7', 'Q');
      return false;
    case 3:  // BeiDou
      if (sig_id == 0 || sig_id == 1) return set('2', 'I');
      if (sig_id == 2 || sig_id == 3) return set('7', 'I');
      if (sig_id == 5) return set('1', 'P');
      if (sig_id == 7) return set('5', 'P');
      return false;
    case 5:  // QZSS
      if (sig_id == 0) return set('1', 'C');
      if (sig_id == 4) return set('2', 'S');
      if (sig_id == 5) return set('2', 'L');
      return false;
    case 6:  // GLONASS
      if (sig_id == 0) return set('1', 'C');
      if (sig_id == 2) return set('2', 'C');
      return false;
    default: return false;
  }
}

bool System(int gnss_id, int sv_id, SatId* sat) {
  switch (gnss_id) {
    case 0: *sat = {GnssSystem::kGps, sv_id}; return sv_id >= 1 && sv_id <= 32;
    case 1: *sat = {GnssSystem::kSbas, sv_id - 100}; return sv_id >= 120 && sv_id <= 158;
    case 2: *sat = {GnssSystem::kGalileo, sv_id}; return sv_id >= 1 && sv_id <= 36;
    case 3: *sat = {GnssSystem::kBeidou, sv_id}; return sv_id >= 1 && sv_id <= 63;
    case 5: *sat = {GnssSystem::kQzss, sv_id}; return sv_id >= 1 && sv_id <= 10;
    case 6: *sat = {GnssSystem::kGlonass, sv_id}; return sv_id >= 1 && sv_id <= 32;
    default: return false;
  }
}

}  // namespace

bool DecodeRawxPayload(const uint8_t* p, size_t size, ObsEpoch* epoch, RawxInfo* info, std::string* error) {
  auto fail = [&](const std::string& m) {
    if (error) *error = m;
    return false;
  };
  if (size < 16) return fail("RXM-RAWX payload of " + std::to_string(size) + " bytes, header needs 16");
  RawxInfo in;
  in.rcv_tow_s = Get<double>(p);
  in.week = Get<uint16_t>(p + 8);
  in.leap_seconds = Get<int8_t>(p + 10);
  in.num_meas = p[11];
  in.leap_valid = (p[12] & 1) != 0;
  in.clock_reset = (p[12] & 2) != 0;
  in.version = p[13];
  if (size != 16 + 32 * static_cast<size_t>(in.num_meas))
    return fail("numMeas " + std::to_string(in.num_meas) + " needs " + std::to_string(16 + 32 * in.num_meas) +
                " payload bytes, got " + std::to_string(size));
  if (!std::isfinite(in.rcv_tow_s) || in.rcv_tow_s < 0.0 || in.rcv_tow_s >= 604800.0 + 1.0)
    return fail("rcvTow out of range");
  // Full GPS week (u-blox resolves the 10-bit rollover). 9999 is year 2171: anything above is a
  // corrupted field, and would overflow the int64 ns time.
  if (in.week > 9999) return fail("week " + std::to_string(in.week) + " out of range");
  epoch->sats.clear();
  epoch->flag = 0;
  epoch->rcv_clock_offset_s = 0.0;
  epoch->time = GnssTime::FromWeekTow(TimeSystem::kGpst, in.week, in.rcv_tow_s);
  for (int i = 0; i < in.num_meas; ++i) {
    const uint8_t* m = p + 16 + 32 * i;
    const int gnss_id = m[20], sv_id = m[21], sig_id = m[22], freq_id = m[23];
    SatId sat;
    char band = 0, attr = 0;
    if (!System(gnss_id, sv_id, &sat) || !SignalCode(gnss_id, sig_id, &band, &attr)) {
      ++in.skipped_signals;
      continue;
    }
    SatObs* so = nullptr;
    for (SatObs& s : epoch->sats)
      if (s.sat == sat) so = &s;
    if (!so) {
      epoch->sats.push_back(SatObs{});
      so = &epoch->sats.back();
      so->sat = sat;
    }
    if (sat.system == GnssSystem::kGlonass && freq_id <= 13) so->glo_freq_channel = freq_id - 7;
    SignalObs* s = so->FindOrAdd(band, attr);
    const uint8_t trk = m[30];
    s->flags = trk & 0x0F;
    s->pseudorange_m = (trk & 1) ? Get<double>(m) : kNaN;
    s->carrier_cycles = (trk & 2) ? Get<double>(m + 8) : kNaN;
    s->doppler_hz = Get<float>(m + 16);
    s->lock_time_s = Get<uint16_t>(m + 24) * 1e-3;
    s->cn0_dbhz = m[26];
    s->pseudorange_std_m = 0.01 * std::ldexp(1.0, m[27] & 0x0F);
    s->carrier_std_cycles = 0.004 * (m[28] & 0x0F);
    s->doppler_std_hz = 0.002 * std::ldexp(1.0, m[29] & 0x0F);
    s->lli = (trk & 2) && !(trk & 4) ? 2 : 0;  // RINEX LLI bit 1: half-cycle ambiguity unresolved
  }
  if (info) *info = in;
  return true;
}

UbxReader::UbxReader(std::istream& in, std::string source_name) : in_(in), name_(std::move(source_name)) {}

bool UbxReader::ReadByte(uint8_t* b) {
  const int c = in_.get();
  if (c == std::char_traits<char>::eof()) return false;
  *b = static_cast<uint8_t>(c);
  ++offset_;
  return true;
}

bool UbxReader::Next(ObsEpoch* epoch, RawxInfo* info, ReadError* err) {
  if (err) *err = ReadError{};
  auto fail = [&](long at, const std::string& field, const std::string& msg) {
    if (err) {
      err->source = name_;
      err->byte_offset = at;
      err->field = field;
      err->message = msg;
    }
    return false;
  };
  std::vector<uint8_t> payload;
  for (;;) {
    uint8_t b = 0;
    // Sync search.
    long start = offset_;
    if (!ReadByte(&b)) return false;
    if (b != kSync1) {
      ++garbage_;
      continue;
    }
    if (!ReadByte(&b)) return fail(start, "sync", "truncated frame: input ends after the first sync byte");
    if (b != kSync2) {
      garbage_ += 2;
      if (b == kSync1) {  // could be the start of the next frame
        in_.unget();
        --offset_;
        --garbage_;
      }
      continue;
    }
    uint8_t hdr[4];
    for (uint8_t& h : hdr)
      if (!ReadByte(&h)) return fail(start, "header", "truncated frame: input ends inside the UBX header");
    const uint8_t cls = hdr[0], id = hdr[1];
    const size_t len = hdr[2] | (static_cast<size_t>(hdr[3]) << 8);
    if (len > kMaxPayload + 1024) return fail(start, "length", "frame length " + std::to_string(len) + " too large");
    payload.resize(len);
    if (len && !in_.read(reinterpret_cast<char*>(payload.data()), static_cast<std::streamsize>(len))) {
      offset_ += in_.gcount();
      return fail(start, "payload", "truncated frame: " + std::to_string(len) + "-byte payload, input ends after " +
                                        std::to_string(in_.gcount()));
    }
    offset_ += static_cast<long>(len);
    uint8_t ck[2];
    for (uint8_t& c : ck)
      if (!ReadByte(&c)) return fail(start, "checksum", "truncated frame: input ends before the checksum");
    // 8-bit Fletcher over class, id, length and payload.
    uint8_t a = 0, bb = 0;
    auto acc = [&](uint8_t x) {
      a = static_cast<uint8_t>(a + x);
      bb = static_cast<uint8_t>(bb + a);
    };
    for (uint8_t h : hdr) acc(h);
    for (uint8_t x : payload) acc(x);
    if (a != ck[0] || bb != ck[1]) {
      char buf[96];
      std::snprintf(buf, sizeof(buf), "checksum mismatch in frame class 0x%02X id 0x%02X (got %02X %02X, computed %02X %02X)",
                    cls, id, ck[0], ck[1], a, bb);
      return fail(start, "checksum", buf);
    }
    ++frames_;
    if (cls != kClassRxm || id != kIdRawx) {
      ++other_;
      continue;
    }
    std::string msg;
    RawxInfo local;
    if (!DecodeRawxPayload(payload.data(), payload.size(), epoch, &local, &msg)) return fail(start, "RXM-RAWX", msg);
    // Cycle slips from lock times.
    for (SatObs& so : epoch->sats)
      for (SignalObs& s : so.signals) {
        const uint32_t key = (static_cast<uint32_t>(so.sat.system) << 24) | (static_cast<uint32_t>(so.sat.prn & 0xFF) << 16) |
                             (static_cast<uint32_t>(static_cast<uint8_t>(s.band)) << 8) |
                             static_cast<uint32_t>(static_cast<uint8_t>(s.attr));
        const uint16_t lock = static_cast<uint16_t>(std::lround(s.lock_time_s * 1e3));
        auto it = last_lock_ms_.find(key);
        if (lock == 0 || (it != last_lock_ms_.end() && lock < it->second)) s.lli |= 1;
        last_lock_ms_[key] = lock;
      }
    if (info) *info = local;
    return true;
  }
}

}  // namespace skygvins::gnss
