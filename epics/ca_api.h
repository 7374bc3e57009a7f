// The project's own declarations of the libca C API (Debian's libca-dev ships no headers).
// Layouts and values from ../shared/docs/channel-access-facts.md, sections A and B, checked against
// Debian's libca.so.4.13.5 (epics-base R7.0.3.1). Only the client's implementation files
// (epics/client*.cpp, epics/client/) may include this file: everything else sees epics/client.h.
#pragma once

#include <cstdint>

extern "C" {

struct ca_client_context;
struct oldChannelNotify;
struct oldSubscription;

typedef struct oldChannelNotify* chid;
typedef struct oldSubscription* evid;
typedef long chtype;
typedef double ca_real;
typedef unsigned capri;

enum ca_preemptive_callback_select { ca_disable_preemptive_callback = 0, ca_enable_preemptive_callback = 1 };
enum channel_state { cs_never_conn = 0, cs_prev_conn = 1, cs_conn = 2, cs_closed = 3 };

// caar: two one-bit fields in one unsigned (read is bit 0, write bit 1 on gcc/x86_64).
struct ca_access_rights {
    unsigned read_access : 1;
    unsigned write_access : 1;
};

// Callback arguments are passed BY VALUE (facts A.2, x86_64 LP64 layouts).
struct connection_handler_args {
    chid chid;
    long op;  // CA_OP_CONN_UP or CA_OP_CONN_DOWN
};
struct access_rights_handler_args {
    chid chid;
    struct ca_access_rights ar;
};
struct event_handler_args {
    void* usr;
    chid chid;
    long type;
    long count;
    const void* dbr;  // NULL unless status == ECA_NORMAL
    int status;
};
struct exception_handler_args {
    void* usr;
    chid chid;  // may be NULL
    long type;
    long count;
    void* addr;
    long stat;
    long op;
    const char* ctx;
    const char* pFile;  // may be NULL
    unsigned lineNo;
};

typedef void caCh(struct connection_handler_args args);
typedef void caArh(struct access_rights_handler_args args);
typedef void caEventCallBackFunc(struct event_handler_args args);
typedef void caExceptionHandler(struct exception_handler_args args);

int ca_context_create(enum ca_preemptive_callback_select select);
void ca_context_destroy(void);
int ca_attach_context(struct ca_client_context* context);
struct ca_client_context* ca_current_context(void);
void ca_detach_context(void);

int ca_create_channel(const char* pChanName, caCh* pConnStateCallback, void* pUserPrivate, capri priority,
                      chid* pChanID);
int ca_clear_channel(chid chan);
enum channel_state ca_state(chid chan);
short ca_field_type(chid chan);
unsigned long ca_element_count(chid chan);
const char* ca_name(chid chan);
void* ca_puser(chid chan);
void ca_set_puser(chid chan, void* puser);
unsigned ca_read_access(chid chan);
unsigned ca_write_access(chid chan);
unsigned ca_get_host_name(chid chan, char* buf, unsigned len);

int ca_array_get(chtype type, unsigned long count, chid chan, void* pValue);
int ca_array_get_callback(chtype type, unsigned long count, chid chan, caEventCallBackFunc* pFunc,
                          void* pArg);
int ca_array_put(chtype type, unsigned long count, chid chan, const void* pValue);
int ca_array_put_callback(chtype type, unsigned long count, chid chan, const void* pValue,
                          caEventCallBackFunc* pFunc, void* pArg);
int ca_create_subscription(chtype type, unsigned long count, chid chan, long mask, caEventCallBackFunc* pFunc,
                           void* pArg, evid* pEventID);
int ca_clear_subscription(evid eventID);

int ca_pend_io(ca_real timeout);
int ca_pend_event(ca_real timeout);
int ca_flush_io(void);
const char* ca_message(long ca_status);
const char* ca_version(void);
int ca_add_exception_event(caExceptionHandler* pfunc, void* pArg);
int ca_replace_access_rights_event(chid chan, caArh* pfunc);

}  // extern "C"

namespace alignd::epics::ca {

// ca_poll is a macro in cadef.h, not a symbol (facts A.0).
inline int ca_poll() {
    return ca_pend_event(1e-12);
}

// Status codes (facts A.4): (msgNo << 3) | severity; success when bit 0 is set.
inline constexpr int ECA_NORMAL = 1;
inline constexpr int ECA_TIMEOUT = 80;
inline constexpr int ECA_BADTYPE = 114;
inline constexpr int ECA_GETFAIL = 152;
inline constexpr int ECA_PUTFAIL = 160;
inline constexpr int ECA_BADCOUNT = 176;
inline constexpr int ECA_BADSTR = 186;
inline constexpr int ECA_DISCONN = 192;
inline constexpr int ECA_EVDISALLOW = 210;
inline constexpr int ECA_NORDACCESS = 368;
inline constexpr int ECA_NOWTACCESS = 376;
inline constexpr int ECA_BADCHID = 410;
inline constexpr int ECA_ISATTACHED = 424;
inline constexpr int ECA_NOTTHREADED = 458;
inline constexpr bool succeeded(long status) {
    return (status & 1) != 0;
}

inline constexpr long CA_OP_CONN_UP = 6;
inline constexpr long CA_OP_CONN_DOWN = 7;
inline constexpr short TYPENOTCONN = -1;
inline constexpr capri CA_PRIORITY_DEFAULT = 0;

// Event masks (caeventmask.h).
inline constexpr long DBE_VALUE = 1;
inline constexpr long DBE_LOG = 2;
inline constexpr long DBE_ALARM = 4;
inline constexpr long DBE_PROPERTY = 8;

// DBR codes (facts B.2): base type + 7 * family.
inline constexpr long DBR_STRING = 0, DBR_SHORT = 1, DBR_FLOAT = 2, DBR_ENUM = 3, DBR_CHAR = 4, DBR_LONG = 5,
                      DBR_DOUBLE = 6;
inline constexpr long FAMILY_PLAIN = 0, FAMILY_STS = 1, FAMILY_TIME = 2, FAMILY_GR = 3, FAMILY_CTRL = 4;
inline constexpr long dbr_code(long base, long family) {
    return base + 7 * family;
}
inline constexpr long LAST_BUFFER_TYPE = 38;

inline constexpr int MAX_STRING_SIZE = 40;
inline constexpr int MAX_UNITS_SIZE = 8;
inline constexpr int MAX_ENUM_STRING_SIZE = 26;
inline constexpr int MAX_ENUM_STATES = 16;
// Seconds from the POSIX epoch to the EPICS epoch (1990-01-01 UTC).
inline constexpr std::int64_t POSIX_TIME_AT_EPICS_EPOCH = 631152000;

// dbr_size[] / dbr_value_size[] / dbr_value_offset[] for codes 0..34 (facts B.3, read out of
// Debian's libca.so). Kept here as constants so that decoding never depends on data symbols.
inline constexpr unsigned short dbr_size[35] = {40,  2,  4,  2,  1,  4,  8,  44,  6,  8,  6,  6,
                                                8,   16, 52, 16, 16, 16, 16, 16,  24, 44, 26, 44,
                                                424, 20, 40, 72, 44, 30, 52, 424, 22, 48, 88};
inline constexpr unsigned short dbr_value_size[7] = {40, 2, 4, 2, 1, 4, 8};
inline constexpr unsigned short dbr_value_offset[35] = {0,   0,  0,  0,  0,  0,  0,  4,   4,  4,  4,  5,
                                                        4,   8,  12, 14, 12, 14, 15, 12,  16, 4,  24, 40,
                                                        422, 19, 36, 64, 4,  28, 48, 422, 21, 44, 80};
inline constexpr unsigned long dbr_size_n(long type, unsigned long count) {
    return count <= 1 ? dbr_size[type] : dbr_size[type] + (count - 1) * dbr_value_size[type % 7];
}

// Common head of every STS/TIME/GR/CTRL structure (facts B.4).
struct dbr_head {
    std::int16_t status;
    std::int16_t severity;
};
struct epicsTimeStamp {
    std::uint32_t secPastEpoch;
    std::uint32_t nsec;
};

}  // namespace alignd::epics::ca
