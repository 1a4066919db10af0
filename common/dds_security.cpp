#include "common/dds_security.hpp"

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <memory>

#include <openssl/bio.h>
#include <openssl/err.h>
#include <openssl/pem.h>
#include <openssl/pkcs7.h>
#include <openssl/x509.h>
#include <openssl/x509_vfy.h>

namespace privflock::dds {

namespace {

template <class T, void (*F)(T*)>
struct Deleter {
  void operator()(T* p) const { F(p); }
};
using BioPtr = std::unique_ptr<BIO, Deleter<BIO, BIO_free_all>>;
using X509Ptr = std::unique_ptr<X509, Deleter<X509, X509_free>>;
using KeyPtr = std::unique_ptr<EVP_PKEY, Deleter<EVP_PKEY, EVP_PKEY_free>>;
using StorePtr = std::unique_ptr<X509_STORE, Deleter<X509_STORE, X509_STORE_free>>;
using StoreCtxPtr = std::unique_ptr<X509_STORE_CTX, Deleter<X509_STORE_CTX, X509_STORE_CTX_free>>;
using Pkcs7Ptr = std::unique_ptr<PKCS7, Deleter<PKCS7, PKCS7_free>>;

[[noreturn]] void fail(const std::string& path, const std::string& what) {
  ERR_clear_error();
  throw SecurityError("security file " + path + ": " + what);
}

std::string openssl_error() {
  const unsigned long e = ERR_get_error();
  if (e == 0) return "";
  char buf[256];
  ERR_error_string_n(e, buf, sizeof buf);
  return std::string(" (") + buf + ")";
}

// The file's bytes in a memory BIO; fails when it is missing or unreadable.
BioPtr read_file(const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) fail(path, "does not exist");
  if (!std::filesystem::is_regular_file(path, ec)) fail(path, "is not a regular file");
  std::ifstream in(path, std::ios::binary);
  if (!in) fail(path, "cannot be read (permissions?)");
  std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (in.bad()) fail(path, "cannot be read");
  if (bytes.empty()) fail(path, "is empty");
  BIO* mem = BIO_new(BIO_s_mem());
  BIO_write(mem, bytes.data(), static_cast<int>(bytes.size()));
  return BioPtr(mem);
}

// What a memory BIO holds.
std::string mem_text(BIO* b) {
  char* data = nullptr;
  const long n = BIO_get_mem_data(b, &data);
  return std::string(data, static_cast<std::size_t>(n));
}

std::string asn1_time(const ASN1_TIME* t) {
  BioPtr b(BIO_new(BIO_s_mem()));
  ASN1_TIME_print(b.get(), t);
  return mem_text(b.get());
}

std::string subject_rfc2253(X509* cert) {
  BioPtr b(BIO_new(BIO_s_mem()));
  X509_NAME_print_ex(b.get(), X509_get_subject_name(cert), 0, XN_FLAG_RFC2253);
  return mem_text(b.get());
}

// A PEM certificate, valid now.
X509Ptr read_certificate(const std::string& path) {
  auto bio = read_file(path);
  X509Ptr cert(PEM_read_bio_X509(bio.get(), nullptr, nullptr, nullptr));
  if (!cert) fail(path, "is not a PEM certificate" + openssl_error());
  if (X509_cmp_current_time(X509_get0_notBefore(cert.get())) > 0)
    fail(path, "certificate is not valid yet (valid from " + asn1_time(X509_get0_notBefore(cert.get())) + ")");
  if (X509_cmp_current_time(X509_get0_notAfter(cert.get())) < 0)
    fail(path, "certificate expired on " + asn1_time(X509_get0_notAfter(cert.get())));
  return cert;
}

StorePtr store_of(X509* ca) {
  StorePtr store(X509_STORE_new());
  X509_STORE_add_cert(store.get(), ca);
  return store;
}

// `cert` (read from `path`) is signed by `ca` (read from `ca_path`).
void check_issued_by(X509* cert, const std::string& path, X509* ca, const std::string& ca_path) {
  auto store = store_of(ca);
  StoreCtxPtr ctx(X509_STORE_CTX_new());
  X509_STORE_CTX_init(ctx.get(), store.get(), cert, nullptr);
  if (X509_verify_cert(ctx.get()) != 1) {
    const int err = X509_STORE_CTX_get_error(ctx.get());
    fail(path, "certificate '" + subject_rfc2253(cert) + "' is not signed by the identity CA " + ca_path + " (" +
                   X509_verify_cert_error_string(err) + ")");
  }
}

// The signed text of an S/MIME document signed by `ca` and by no other certificate.
std::string check_signed_by(const std::string& path, X509* ca, const std::string& ca_path) {
  auto bio = read_file(path);
  BIO* content_raw = nullptr;
  Pkcs7Ptr p7(SMIME_read_PKCS7(bio.get(), &content_raw));
  BioPtr content(content_raw);
  if (!p7) fail(path, "is not an S/MIME signed document" + openssl_error());
  STACK_OF(X509)* signers = sk_X509_new_null();
  sk_X509_push(signers, ca);
  auto store = store_of(ca);
  BioPtr out(BIO_new(BIO_s_mem()));
  // NOINTERN: the signer must be `ca` itself, not a certificate the document
  // carries; NOVERIFY: `ca` is the trust anchor, and a CA certificate need not
  // carry the S/MIME purpose.
  const int ok = PKCS7_verify(p7.get(), signers, store.get(), content.get(), out.get(),
                              PKCS7_NOINTERN | PKCS7_NOVERIFY | PKCS7_TEXT);
  sk_X509_free(signers);
  if (ok != 1) fail(path, "is not signed by the permissions CA " + ca_path + openssl_error());
  return mem_text(out.get());
}

}  // namespace

SecurityFiles check_security_dir(const std::string& dir) {
  std::error_code ec;
  if (!std::filesystem::is_directory(dir, ec))
    throw SecurityError("security folder " + dir + " does not exist (or is not a folder)");
  const std::filesystem::path d = std::filesystem::absolute(dir, ec);
  SecurityFiles f;
  f.identity_ca = (d / "identity_ca.pem").string();
  f.certificate = (d / "cert.pem").string();
  f.private_key = (d / "key.pem").string();
  f.permissions_ca = (d / "permissions_ca.pem").string();
  f.governance = (d / "governance.p7s").string();
  f.permissions = (d / "permissions.p7s").string();

  const X509Ptr identity_ca = read_certificate(f.identity_ca);
  const X509Ptr cert = read_certificate(f.certificate);
  check_issued_by(cert.get(), f.certificate, identity_ca.get(), f.identity_ca);
  {
    auto bio = read_file(f.private_key);
    KeyPtr key(PEM_read_bio_PrivateKey(bio.get(), nullptr, nullptr, nullptr));
    if (!key) fail(f.private_key, "is not an unencrypted PEM private key" + openssl_error());
    if (X509_check_private_key(cert.get(), key.get()) != 1)
      fail(f.private_key, "is not the key of the certificate " + f.certificate);
  }
  const X509Ptr permissions_ca = read_certificate(f.permissions_ca);
  if (X509_cmp(permissions_ca.get(), identity_ca.get()) == 0)
    fail(f.permissions_ca, "is the identity CA itself: the permissions CA must be a separate CA (CVE-2023-24010)");
  check_signed_by(f.governance, permissions_ca.get(), f.permissions_ca);
  const std::string permissions = check_signed_by(f.permissions, permissions_ca.get(), f.permissions_ca);
  const std::string subject = subject_rfc2253(cert.get());
  if (permissions.find("<subject_name>" + subject + "</subject_name>") == std::string::npos)
    fail(f.permissions, "grants nothing to this node's certificate subject '" + subject + "' (" + f.certificate + ")");
  return f;
}

void apply_security(fdds::DomainParticipantQos& qos, const SecurityFiles& f) {
  using eprosima::fastrtps::rtps::DiscoveryProtocol_t;
  const auto protocol = qos.wire_protocol().builtin.discovery_config.discoveryProtocol;
  const char* ds = std::getenv("ROS_DISCOVERY_SERVER");
  if (protocol != DiscoveryProtocol_t::SIMPLE || (ds && *ds))
    throw SecurityError(
        "DDS Security cannot be combined with a Discovery Server in Fast DDS 2.9.1 (it aborts)" +
        std::string(ds && *ds ? ": unset ROS_DISCOVERY_SERVER" : ": the profile's discovery protocol is not SIMPLE") +
        "; for a network without multicast use unicast peers (deploy/fastdds/unicast-peers.xml)");
  auto& props = qos.properties().properties();
  const auto set = [&props](const std::string& name, const std::string& value) {
    for (auto& p : props)
      if (p.name() == name) {
        p.value() = value;
        return;
      }
    props.emplace_back(name, value);
  };
  const auto uri = [](const std::string& path) { return "file://" + path; };
  set("dds.sec.auth.plugin", "builtin.PKI-DH");
  set("dds.sec.auth.builtin.PKI-DH.identity_ca", uri(f.identity_ca));
  set("dds.sec.auth.builtin.PKI-DH.identity_certificate", uri(f.certificate));
  set("dds.sec.auth.builtin.PKI-DH.private_key", uri(f.private_key));
  set("dds.sec.access.plugin", "builtin.Access-Permissions");
  set("dds.sec.access.builtin.Access-Permissions.permissions_ca", uri(f.permissions_ca));
  set("dds.sec.access.builtin.Access-Permissions.governance", uri(f.governance));
  set("dds.sec.access.builtin.Access-Permissions.permissions", uri(f.permissions));
  set("dds.sec.crypto.plugin", "builtin.AES-GCM-GMAC");
}

}  // namespace privflock::dds
