#pragma once
// The files of a DDS Security identity directory (made by hov_pki), checked before Fast DDS reads
// them. Fast DDS 2.9.1 reports a bad one as "Cannot create participant due to initialization
// error", naming neither the file nor what is wrong with it; this names both.
#include <filesystem>
#include <string>

namespace hov::mw {

/// Checks, in this order, and throws MiddlewareError "--security DIR: FILE: CHECK: detail" at the
/// first that fails:
///   - every file is there and readable (identity_ca.pem, cert.pem, key.pem, permissions_ca.pem,
///     governance.p7s, permissions.p7s);
///   - identity_ca.pem, cert.pem and permissions_ca.pem are PEM certificates, key.pem a PEM
///     private key;
///   - cert.pem is signed by identity_ca.pem and valid now (OpenSSL's verification, as Fast DDS's);
///   - key.pem is the private key of cert.pem;
///   - governance.p7s and permissions.p7s are S/MIME documents signed by permissions_ca.pem (as
///     Fast DDS reads them: PKCS7_TEXT);
///   - the permissions have a grant whose subject_name is cert.pem's subject (RFC 2253);
///   - `domain` is among the domains of that grant's allow rules and of the governance's domain
///     rules. Fast DDS 2.9.1 checks neither (check_subject_name erases the rules of other domains
///     from a grant it has already moved away; check_create_participant ignores its domain_id), so
///     a PKI's --domains would restrict nothing without this.
void check_identity(const std::string& security_dir, int domain);

/// cert.pem's subject as RFC 2253 text (what the permissions' subject_name must be); "" if unreadable.
std::string certificate_subject(const std::filesystem::path& certificate);

}  // namespace hov::mw
