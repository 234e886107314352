amc_add_test(NAME test_monitor
             SOURCES run_summary_test.cpp csv_table_test.cpp rate_stats_test.cpp json_test.cpp record_file_test.cpp
                     topic_graph_test.cpp
             LIBS amc_monitor)
