# TIMEOUT: 180-370 s under ASan + UBSan on a 2-core machine (idle / busy);
# COST: 163 s (clang++, session 17).
hamon_add_test(track SOURCES test_track.cpp TIMEOUT 1200 COST 163)
