# Tests for coordinator/cluster/.

# The dispatch ledger on a fake clock (no Fast DDS participant is created).
privflock_add_gtest(test_dispatch_ledger SOURCES test_dispatch_ledger.cpp LIBS privflock_cluster)
