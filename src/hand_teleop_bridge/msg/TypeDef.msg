# One message type's layout as rosapi/message_details returns it (fieldarraylen: -1 scalar, 0 variable array, N fixed).
string type
string[] fieldnames
string[] fieldtypes
int32[] fieldarraylen
string[] examples
string[] constnames
string[] constvalues
