# Cumulative encoder ticks of both wheels (INTERFACES.md). The counters wrap like int32.
Header header
int32 left            # cumulative ticks, wraps like an int32 counter
int32 right
