// DDS Security for every privflock participant (docs/design.md "Security"):
// the files a node needs, checked before Fast DDS sees them, and the Fast DDS
// properties that turn the builtin plugins on (PKI-DH authentication,
// Access-Permissions, AES-GCM-GMAC).
//
// A node's folder, as deploy/security/make-pki.sh writes it (nodes/NODE/):
//   identity_ca.pem     the identity CA certificate
//   cert.pem            this node's certificate, signed by the identity CA
//   key.pem             this node's private key (secret)
//   permissions_ca.pem  the permissions CA certificate
//   governance.p7s      the domain's governance, S/MIME-signed by the permissions CA
//   permissions.p7s     this node's permissions, S/MIME-signed by the permissions CA
#pragma once

#include <stdexcept>
#include <string>

#include <fastdds/dds/domain/qos/DomainParticipantQos.hpp>

namespace privflock::dds {

namespace fdds = eprosima::fastdds::dds;

// A node's security files are missing, unreadable, expired, not yet valid,
// signed by the wrong CA, or cannot be combined with the participant's
// discovery settings. what() names the file and says what is wrong. Programs
// exit 2 on it (a usage error: the operator gave the wrong files).
class SecurityError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// The absolute paths of a node's six files.
struct SecurityFiles {
  std::string identity_ca;
  std::string certificate;
  std::string private_key;
  std::string permissions_ca;
  std::string governance;
  std::string permissions;
};

// Checks the files in `dir` with OpenSSL and returns their paths. Checked: each
// file exists and can be read and parsed; no certificate is expired or not yet
// valid; cert.pem is signed by identity_ca.pem and key.pem is its key;
// governance.p7s and permissions.p7s carry a valid S/MIME signature by
// permissions_ca.pem (and by no other certificate); permissions.p7s grants
// cert.pem's subject. Throws SecurityError naming the first bad file.
SecurityFiles check_security_dir(const std::string& dir);

// Sets the DDS Security properties of `qos` for `files`. Throws SecurityError
// when `qos` uses a Discovery Server (or ROS_DISCOVERY_SERVER is set): Fast
// DDS 2.9.1 aborts when security and a discovery server are combined; use
// simple discovery or unicast peers (deploy/fastdds/unicast-peers.xml).
void apply_security(fdds::DomainParticipantQos& qos, const SecurityFiles& files);

}  // namespace privflock::dds
