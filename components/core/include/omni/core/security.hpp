// DDS Security (the OMG DDS Security standard, Fast DDS's built-in plugins) for a
// Context, set up the way ROS 2 does it (SROS2): a keystore of enclaves, chosen with
// ROS 2's environment variables.
//
//   ROS_SECURITY_ENABLE=true            turn security on (anything else: off)
//   ROS_SECURITY_KEYSTORE=DIR           the keystore (omni security create-keystore DIR)
//   ROS_SECURITY_STRATEGY=Enforce       refuse to start without the enclave's files;
//                                       Permissive (ROS 2's default): run unsecured
//                                       with a warning when the enclave does not exist
//   ROS_SECURITY_ENCLAVE_OVERRIDE=/x    the enclave (else ContextOptions, else "/")
//
// A keystore is laid out exactly like `ros2 security create-keystore`'s:
//   DIR/public/{ca,identity_ca,permissions_ca}.cert.pem
//   DIR/private/{ca,identity_ca,permissions_ca}.key.pem
//   DIR/enclaves/governance.{xml,p7s}
//   DIR/enclaves/<enclave>/{cert.pem,key.pem,identity_ca.cert.pem,permissions_ca.cert.pem,
//                           governance.p7s,permissions.xml,permissions.p7s}
// so a ROS 2 user's keystore works here and ours works with rmw_fastrtps.
//
// Fast DDS's own validation of these files is terse (a log line, then no
// participant), so every file is checked here first with OpenSSL: present,
// certificates signed by the keystore's CAs and within their validity, the key
// matching the certificate, governance and permissions signed by the
// permissions CA, the permissions granted to this certificate's subject and not
// expired. SecurityError names the file and what is wrong with it.
#pragma once

#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace omni::core::security {

class SecurityError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// The files of one enclave (absolute paths).
struct EnclaveFiles {
  std::string keystore, enclave, dir;
  std::string identity_ca, certificate, private_key;
  std::string permissions_ca, governance, permissions, permissions_xml;
};

// What a Context uses (resolve()).
struct Settings {
  bool enabled = false;
  bool enforce = true;
  std::string keystore;
  std::string enclave = "/";
};

// Settings from explicit options ("" -> the environment, as above). An explicit
// keystore turns security on with strategy Enforce. Throws SecurityError for a bad
// enclave name, ROS_SECURITY_ENABLE=true without ROS_SECURITY_KEYSTORE, or an
// unknown ROS_SECURITY_STRATEGY.
Settings resolve(const std::string& keystore_option, const std::string& enclave_option);

// "/omni/controller" and "/" are valid; throws SecurityError otherwise.
void validate_enclave_name(const std::string& enclave);

// keystore/enclaves/<enclave>/... Throws SecurityError naming the first missing file.
EnclaveFiles locate(const std::string& keystore, const std::string& enclave);
bool exists(const std::string& keystore, const std::string& enclave);  // every file present

// The OpenSSL checks above. Throws SecurityError naming the file.
void verify(const EnclaveFiles& files);

// locate() + verify(); returns the files.
EnclaveFiles check_enclave(const std::string& keystore, const std::string& enclave);

// The Fast DDS participant properties (dds.sec.*) that turn on PKI-DH
// authentication, Access-Permissions and AES-GCM-GMAC for these files.
std::vector<std::pair<std::string, std::string>> participant_properties(const EnclaveFiles& files);

// Which enclave a process uses when it is not told: a process with one component
// uses the component's node name ("/omni/controller"), a container of several its
// own name in its namespace ("/omni/paper_graph").
std::string default_enclave(const std::string& ns, const std::string& process_name,
                            const std::vector<std::string>& node_names);

}  // namespace omni::core::security
