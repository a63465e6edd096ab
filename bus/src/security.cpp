// SPDX-License-Identifier: Apache-2.0
#include "corral/bus/security.h"

#include <openssl/bio.h>
#include <openssl/err.h>
#include <openssl/pem.h>
#include <openssl/pkcs7.h>
#include <openssl/x509.h>
#include <openssl/x509_vfy.h>

#include <algorithm>
#include <cstdio>
#include <fastdds/dds/log/Log.hpp>
#include <filesystem>
#include <memory>
#include <sstream>

#include "corral/bus/bus.h"
#include "corral/bus/process.h"

namespace corral::bus::sec {

namespace fs = std::filesystem;
namespace dds = eprosima::fastdds::dds;

void check_store_dir(const std::string& dir) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec))
    throw BusError("--security " + dir +
                       ": no such key store (make one with `corral security init " + dir + "`)",
                   true);
}

Files files_for(const std::string& dir, const std::string& identity) {
  const fs::path d(dir);
  Files f;
  f.identity_ca = (d / "identity_ca.pem").string();
  f.permissions_ca = (d / "permissions_ca.pem").string();
  f.governance = (d / "governance.p7s").string();
  f.cert = (d / identity / "cert.pem").string();
  f.key = (d / identity / "key.pem").string();
  f.permissions = (d / identity / "permissions.p7s").string();
  return f;
}

std::string identity_name(const std::string& role, int vid) {
  return role == "vehicle" ? "vehicle-" + std::to_string(vid) : role;
}

std::string subject_rfc2253(const std::string& identity) {
  return "CN=corral-" + identity + ",O=corral";
}
std::string subject_openssl(const std::string& identity) {
  return "/O=corral/CN=corral-" + identity;
}

namespace {

[[noreturn]] void bad(const std::string& what) {
  throw BusError(what, true);
}

std::string ssl_error() {
  const unsigned long e = ERR_get_error();
  ERR_clear_error();
  if (!e) return "not in PEM / S/MIME form";
  char buf[256];
  ERR_error_string_n(e, buf, sizeof buf);
  return buf;
}

struct BioFree {
  void operator()(BIO* b) const { BIO_free(b); }
};
struct X509Free {
  void operator()(X509* x) const { X509_free(x); }
};
struct KeyFree {
  void operator()(EVP_PKEY* k) const { EVP_PKEY_free(k); }
};
struct StoreFree {
  void operator()(X509_STORE* s) const { X509_STORE_free(s); }
};
struct CtxFree {
  void operator()(X509_STORE_CTX* c) const { X509_STORE_CTX_free(c); }
};
struct P7Free {
  void operator()(PKCS7* p) const { PKCS7_free(p); }
};
using Bio = std::unique_ptr<BIO, BioFree>;
using Cert = std::unique_ptr<X509, X509Free>;

Bio open_file(const std::string& path, const std::string& what) {
  std::error_code ec;
  if (!fs::exists(path, ec))
    bad(what + " " + path + ": no such file (make a key store with `corral security init DIR`)");
  if (!fs::is_regular_file(path, ec)) bad(what + " " + path + ": not a regular file");
  Bio b(BIO_new_file(path.c_str(), "r"));
  if (!b) bad(what + " " + path + ": cannot read (" + ssl_error() + ")");
  return b;
}

Cert read_cert(const std::string& path, const std::string& what) {
  Bio b = open_file(path, what);
  Cert c(PEM_read_bio_X509(b.get(), nullptr, nullptr, nullptr));
  if (!c) bad(what + " " + path + ": not a PEM X.509 certificate (" + ssl_error() + ")");
  return c;
}

/// A store trusting only `ca`.
std::unique_ptr<X509_STORE, StoreFree> store_of(X509* ca) {
  std::unique_ptr<X509_STORE, StoreFree> s(X509_STORE_new());
  X509_STORE_add_cert(s.get(), ca);
  return s;
}

/// Verifies `cert` against `ca` (signature, validity dates); "" when good.
std::string verify_against(X509* cert, X509* ca) {
  auto store = store_of(ca);
  std::unique_ptr<X509_STORE_CTX, CtxFree> ctx(X509_STORE_CTX_new());
  X509_STORE_CTX_init(ctx.get(), store.get(), cert, nullptr);
  if (X509_verify_cert(ctx.get()) == 1) return {};
  return X509_verify_cert_error_string(X509_STORE_CTX_get_error(ctx.get()));
}

/// The signed text of an S/MIME document verified against `ca`.
std::string read_signed(const std::string& path, const std::string& what, X509* ca) {
  Bio b = open_file(path, what);
  BIO* content = nullptr;
  std::unique_ptr<PKCS7, P7Free> p7(SMIME_read_PKCS7(b.get(), &content));
  Bio content_owner(content);
  if (!p7) bad(what + " " + path + ": not an S/MIME signed document (" + ssl_error() + ")");
  auto store = store_of(ca);
  Bio out(BIO_new(BIO_s_mem()));
  if (PKCS7_verify(p7.get(), nullptr, store.get(), content, out.get(), PKCS7_TEXT) != 1)
    bad(what + " " + path + ": signature does not verify against the permissions CA (" +
        ssl_error() + ")");
  char* data = nullptr;
  const long n = BIO_get_mem_data(out.get(), &data);
  return std::string(data, static_cast<std::size_t>(n));
}

std::string subject_of(X509* c) {
  Bio b(BIO_new(BIO_s_mem()));
  X509_NAME_print_ex(b.get(), X509_get_subject_name(c), 0, XN_FLAG_RFC2253);
  char* data = nullptr;
  const long n = BIO_get_mem_data(b.get(), &data);
  return std::string(data, static_cast<std::size_t>(n));
}

/// "CN=a, O=b" -> {"CN=a", "O=b"} (order and blanks around commas do not matter).
std::set<std::string> name_parts(const std::string& s) {
  std::set<std::string> out;
  std::stringstream ss(s);
  std::string part;
  while (std::getline(ss, part, ',')) {
    const auto a = part.find_first_not_of(" \t\n");
    const auto z = part.find_last_not_of(" \t\n");
    if (a != std::string::npos) out.insert(part.substr(a, z - a + 1));
  }
  return out;
}

std::string between(const std::string& text, const std::string& open, const std::string& close) {
  const auto a = text.find(open);
  if (a == std::string::npos) return {};
  const auto z = text.find(close, a + open.size());
  if (z == std::string::npos) return {};
  return text.substr(a + open.size(), z - a - open.size());
}

std::string strip_file_uri(const std::string& v) {
  return v.rfind("file://", 0) == 0 ? v.substr(7) : v;
}

std::size_t edit_distance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> d(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) d[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t prev = d[0];
    d[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t t = d[j];
      d[j] = std::min({d[j] + 1, d[j - 1] + 1, prev + (a[i - 1] == b[j - 1] ? 0 : 1)});
      prev = t;
    }
  }
  return d[b.size()];
}

const std::vector<std::string>& known_properties() {
  static const std::vector<std::string> k = [] {
    std::vector<std::string> v = {kAuthPlugin, kAccessPlugin, kCryptoPlugin, "dds.sec.log.plugin"};
    for (const char* s :
         {"identity_ca", "identity_certificate", "identity_crl", "private_key", "password"})
      v.push_back(std::string(kAuthPrefix) + s);
    for (const char* s : {"permissions_ca", "governance", "permissions"})
      v.push_back(std::string(kAccessPrefix) + s);
    for (const char* s : {"logging_level", "log_file", "distribute"})
      v.push_back(std::string("dds.sec.log.builtin.DDS_LogTopic.") + s);
    return v;
  }();
  return k;
}

}  // namespace

void precheck(const Files& f) {
  ERR_clear_error();
  Cert id_ca = read_cert(f.identity_ca, "identity CA");
  Cert perm_ca = read_cert(f.permissions_ca, "permissions CA");
  Cert cert = read_cert(f.cert, "identity certificate");
  const std::string why = verify_against(cert.get(), id_ca.get());
  if (!why.empty())
    bad("identity certificate " + f.cert + ": does not verify against the identity CA " +
        f.identity_ca + ": " + why);
  {
    Bio b = open_file(f.key, "private key");
    std::unique_ptr<EVP_PKEY, KeyFree> key(
        PEM_read_bio_PrivateKey(b.get(), nullptr, nullptr, nullptr));
    if (!key)
      bad("private key " + f.key +
          ": not a PEM private key (or encrypted; corral keys have no password): " + ssl_error());
    if (X509_check_private_key(cert.get(), key.get()) != 1)
      bad("private key " + f.key + ": does not belong to the certificate " + f.cert);
  }
  const std::string gov = read_signed(f.governance, "governance", perm_ca.get());
  if (gov.find("<domain_access_rules>") == std::string::npos)
    bad("governance " + f.governance + ": no <domain_access_rules> in the signed document");
  const std::string perm = read_signed(f.permissions, "permissions", perm_ca.get());
  const std::string subject = between(perm, "<subject_name>", "</subject_name>");
  if (subject.empty())
    bad("permissions " + f.permissions + ": no <subject_name> in the signed document");
  const std::string cert_subject = subject_of(cert.get());
  if (name_parts(subject) != name_parts(cert_subject))
    bad("permissions " + f.permissions + ": subject '" + subject + "' is not the certificate's ('" +
        cert_subject + "' in " + f.cert + ")");
}

void add_properties(dds::DomainParticipantQos& q, const Files& f) {
  auto abs = [](const std::string& p) {
    return "file://" + fs::absolute(p).lexically_normal().string();
  };
  auto& props = q.properties().properties();
  props.emplace_back(kAuthPlugin, kAuthPki);
  props.emplace_back(std::string(kAuthPrefix) + "identity_ca", abs(f.identity_ca));
  props.emplace_back(std::string(kAuthPrefix) + "identity_certificate", abs(f.cert));
  props.emplace_back(std::string(kAuthPrefix) + "private_key", abs(f.key));
  props.emplace_back(kAccessPlugin, kAccessPerm);
  props.emplace_back(std::string(kAccessPrefix) + "permissions_ca", abs(f.permissions_ca));
  props.emplace_back(std::string(kAccessPrefix) + "governance", abs(f.governance));
  props.emplace_back(std::string(kAccessPrefix) + "permissions", abs(f.permissions));
  props.emplace_back(kCryptoPlugin, kCryptoAes);
}

bool check_properties(const dds::DomainParticipantQos& q, bool verify) {
  std::map<std::string, std::string> sec;
  for (const auto& p : q.properties().properties())
    if (p.name().rfind("dds.sec.", 0) == 0) sec[p.name()] = p.value();
  if (sec.empty()) return false;
  if (!verify) return true;
  const auto& known = known_properties();
  for (const auto& [name, value] : sec) {
    if (std::find(known.begin(), known.end(), name) != known.end()) continue;
    std::string near;
    std::size_t best = 1000;
    for (const auto& k : known)
      if (const std::size_t d = edit_distance(name, k); d < best) best = d, near = k;
    bad("security property '" + name +
        "' is not one Fast DDS 2.9 knows (it would be ignored and the plugin left off)" +
        (best <= 4 ? "; did you mean '" + near + "'?" : std::string()));
  }
  const std::pair<const char*, const char*> plugins[] = {
      {kAuthPlugin, kAuthPki}, {kAccessPlugin, kAccessPerm}, {kCryptoPlugin, kCryptoAes}};
  for (const auto& [name, value] : plugins) {
    auto it = sec.find(name);
    if (it == sec.end())
      bad(std::string("security asked for but '") + name + "' is not set (expected " + value + ")");
    if (it->second != value)
      bad(std::string("security property '") + name + "' = '" + it->second +
          "': not a builtin plugin (expected '" + value + "')");
  }
  for (const std::string& p :
       {std::string(kAuthPrefix) + "identity_ca", std::string(kAuthPrefix) + "identity_certificate",
        std::string(kAuthPrefix) + "private_key", std::string(kAccessPrefix) + "permissions_ca",
        std::string(kAccessPrefix) + "governance", std::string(kAccessPrefix) + "permissions"})
    if (!sec.count(p)) bad("security asked for but '" + p + "' is not set");
  Files f;
  f.identity_ca = strip_file_uri(sec[std::string(kAuthPrefix) + "identity_ca"]);
  f.cert = strip_file_uri(sec[std::string(kAuthPrefix) + "identity_certificate"]);
  f.key = strip_file_uri(sec[std::string(kAuthPrefix) + "private_key"]);
  f.permissions_ca = strip_file_uri(sec[std::string(kAccessPrefix) + "permissions_ca"]);
  f.governance = strip_file_uri(sec[std::string(kAccessPrefix) + "governance"]);
  f.permissions = strip_file_uri(sec[std::string(kAccessPrefix) + "permissions"]);
  if (sec.count(std::string(kAuthPrefix) + "password"))
    bad("an encrypted private key (PKI-DH.password) is not supported by corral's checks");
  precheck(f);
  return true;
}

std::atomic<bool> g_canary{false};

namespace {
class PlainLog : public eprosima::fastdds::dds::LogConsumer {
 public:
  explicit PlainLog(std::string who) : who_(std::move(who)) {}
  void Consume(const eprosima::fastdds::dds::Log::Entry& e) override {
    using K = eprosima::fastdds::dds::Log::Kind;
    // Routine while a handshake completes, not a failure; a failure says what failed.
    if (e.message.rfind("No key material yet", 0) == 0) return;
    // The refusal the access-control self-check expects (Participant::check_access_control).
    if (e.message.find(kCanaryTopic) != std::string::npos ||
        (g_canary.load() && e.kind == K::Error))
      return;
    std::string text = e.message;
    std::replace(text.begin(), text.end(), '\n', ' ');
    const char* kind = e.kind == K::Error ? "error" : e.kind == K::Warning ? "warning" : "info";
    std::fprintf(stderr, "%s: Fast DDS %s [%s]: %s%s%s\n", who_.c_str(), kind,
                 e.context.category ? e.context.category : "", text.c_str(),
                 e.context.function ? " -> " : "", e.context.function ? e.context.function : "");
    std::fflush(stderr);
  }

 private:
  std::string who_;
};
}  // namespace

void route_fastdds_log(const std::string& who) {
  static std::once_flag once;
  std::call_once(once, [&] {
    using eprosima::fastdds::dds::Log;
    Log::ClearConsumers();
    Log::RegisterConsumer(std::make_unique<PlainLog>(who));
    Log::SetVerbosity(Log::Kind::Warning);
  });
}

std::string to_string(const Prefix& p) {
  std::string s;
  char b[4];
  for (std::size_t i = 0; i < p.size(); ++i) {
    std::snprintf(b, sizeof b, i ? ".%02x" : "%02x", p[i]);
    s += b;
  }
  return s;
}

void Monitor::count_sample(const dds::InstanceHandle_t& publication) {
  Prefix p;
  const eprosima::fastrtps::rtps::octet* v = publication.value;
  std::copy(v, v + 12, p.begin());
  std::lock_guard<std::mutex> l(mu_);
  ++samples_[p];
}

std::map<std::string, long> Monitor::samples_by_sender() const {
  std::lock_guard<std::mutex> l(mu_);
  std::map<std::string, long> out;
  for (const auto& [p, n] : samples_) out[to_string(p)] = n;
  return out;
}

std::map<std::string, std::string> Monitor::names() const {
  std::lock_guard<std::mutex> l(mu_);
  return names_;
}

void Monitor::on_participant_discovery(dds::DomainParticipant*,
                                       eprosima::fastrtps::rtps::ParticipantDiscoveryInfo&& info) {
  using S = eprosima::fastrtps::rtps::ParticipantDiscoveryInfo;
  if (info.status != S::DISCOVERED_PARTICIPANT) return;
  Prefix p;
  std::copy(info.info.m_guid.guidPrefix.value, info.info.m_guid.guidPrefix.value + 12, p.begin());
  std::lock_guard<std::mutex> l(mu_);
  names_[to_string(p)] = info.info.m_participantName.to_string();
}

#if HAVE_SECURITY
void Monitor::onParticipantAuthentication(
    dds::DomainParticipant*, eprosima::fastrtps::rtps::ParticipantAuthenticationInfo&& info) {
  using A = eprosima::fastrtps::rtps::ParticipantAuthenticationInfo;
  Prefix p;
  std::copy(info.guid.guidPrefix.value, info.guid.guidPrefix.value + 12, p.begin());
  const std::string id = to_string(p);
  if (info.status == A::AUTHORIZED_PARTICIPANT) {
    std::lock_guard<std::mutex> l(mu_);
    if (authorized_set_.insert(id).second) ++authorized_;
  } else {
    ++unauthorized_;
    // Kept visible in the process log: a stranger (or a misconfigured peer) was refused.
    std::fprintf(stderr,
                 "%s: security: remote participant %s failed authentication and is refused\n",
                 who_.c_str(), id.c_str());
    std::fflush(stderr);
  }
}
#endif

}  // namespace corral::bus::sec
