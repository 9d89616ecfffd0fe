start_time: 3.1
