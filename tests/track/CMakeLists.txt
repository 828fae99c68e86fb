hamon_add_test(track SOURCES test_track.cpp)
