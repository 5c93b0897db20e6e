# What became of a recent push: verdict "accepted", "non_finite", "unknown_link", ...; applied
# once a control tick acted on it, with that tick's wall time and sim time.
string client_id
uint32 seq
string verdict
bool applied
builtin_interfaces/Time applied_stamp
float64 applied_sim_time  # s
