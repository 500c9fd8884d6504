# daemon_state: the file JournalStore (journal.jsonl with fdatasync per record, inventory.json
# written atomically: temp file, fsync, rename, fsync of the directory).
add_library(daemon_state STATIC file_journal_store.cpp)
pelletcell_module(daemon_state)
target_link_libraries(daemon_state PUBLIC core_cell core_common)
