#pragma once
// The structure of an A-ASSOCIATE-RQ PDU (PS3.8 9.3.2, 9.3.2.1-2 and Annex D.3.3), checked
// before DCMTK parses it: every item and sub-item fits in its parent and the lengths add up
// exactly, with the lengths the standard gives. DCMTK 3.6.7's parser leaks the lists it has
// built when it meets a malformed request part-way, and a hostile peer can repeat that at
// will; a request refused here is never handed to it. The framing is checked, and the two
// AE titles' characters (a title DCMTK reads as '' is accepted and then leaks when the
// acknowledgement fails, found by fuzz/scp_session_fuzz); the other values (UIDs, syntaxes,
// which AE) are DCMTK's and the association policy's to judge.
#include <cstddef>
#include <span>
#include <string>

namespace divitor::dicom {

// "" when `pdu` (the whole PDU: its 6-byte header and body) is a well-framed A-ASSOCIATE-RQ,
// else what is wrong, naming the item and its byte offset in the PDU.
std::string associateRequestProblem(std::span<const unsigned char> pdu);

}  // namespace divitor::dicom
