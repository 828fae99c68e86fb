# TIMEOUT: 180-370 s under ASan + UBSan on a 2-core machine (idle / busy).
hamon_add_test(track SOURCES test_track.cpp TIMEOUT 1200)
