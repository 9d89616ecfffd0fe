start_time: 0.55
