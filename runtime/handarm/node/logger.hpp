// The logger's role without its I/O: every message of a run becomes one CSV row in the table of its
// channel (one table per channel, the header written before the first row). Where a table's lines go
// is up to the sink factory (files in the app, strings in the tests).
#pragma once

#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <string_view>

#include "handarm/io/csv.hpp"
#include "handarm/node/message_columns.hpp"

namespace handarm::node {

class Logger {
 public:
  // Opens the sink of a channel's table, called once per channel with the channel's suffix ("STATE").
  using SinkFactory = std::function<std::unique_ptr<io::LineSink>(const std::string& channel)>;

  explicit Logger(SinkFactory open_sink, TableLabels labels = {})
      : open_sink_(std::move(open_sink)), labels_(std::move(labels)) {}

  // Names the columns of the tables made from now on (the run's robot and period became known).
  void setLabels(TableLabels labels) { labels_ = std::move(labels); }

  // Appends the row of `message` to the table of `channel`. A message that does not fit the table (a
  // different type, or arrays of another size than the header's) is rejected: not written, counted,
  // and described by lastRejection(). Sink errors (io::IoError) propagate. True if the row was written.
  template <class Message>
  bool record(const std::string& channel, const Message& message) {
    Table* table = tableFor(channel, Message::getTypeName(), message);
    if (table == nullptr) return false;
    line_.clear();
    RowWriter row{line_};
    messageColumns(message, labels_, row);
    if (line_.fieldCount() != table->column_count) {
      reject(channel + " tick " + std::to_string(message.tick) + ": " + std::to_string(line_.fieldCount()) +
             " columns where the header has " + std::to_string(table->column_count) + " (an array changed its size)");
      return false;
    }
    table->sink->writeLine(line_.finish());
    ++rows_written_;
    return true;
  }

  // Rejects a message of a type the logger does not know (the app could not decode it).
  void recordUndecodable(const std::string& channel, int size);

  int64_t rowsWritten() const { return rows_written_; }
  int64_t rejectedCount() const { return rejected_count_; }
  const std::string& lastRejection() const { return last_rejection_; }

 private:
  struct Table {
    std::unique_ptr<io::LineSink> sink;
    std::string type_name;
    int column_count = 0;
  };

  struct HeaderWriter {
    io::CsvLine& line;
    void number(const ColumnName& name, double) { line.addText(name.text()); }
    void integer(const ColumnName& name, int64_t) { line.addText(name.text()); }
    void text(const ColumnName& name, std::string_view) { line.addText(name.text()); }
  };

  struct RowWriter {
    io::CsvLine& line;
    void number(const ColumnName&, double value) { line.addNumber(value); }
    void integer(const ColumnName&, int64_t value) { line.addInteger(value); }
    void text(const ColumnName&, std::string_view value) { line.addText(value); }
  };

  // The channel's table, made (and its header written) for the first message; nullptr (and the
  // message rejected) if the channel's table holds another type.
  template <class Message>
  Table* tableFor(const std::string& channel, const char* type_name, const Message& first) {
    auto it = tables_.find(channel);
    if (it == tables_.end()) {
      Table table;
      table.sink = open_sink_(channel);
      table.type_name = type_name;
      line_.clear();
      HeaderWriter header{line_};
      messageColumns(first, labels_, header);
      table.column_count = line_.fieldCount();
      table.sink->writeLine(line_.finish());
      it = tables_.emplace(channel, std::move(table)).first;
    }
    if (it->second.type_name != type_name) {
      reject(channel + " carries " + it->second.type_name + ", not " + type_name);
      return nullptr;
    }
    return &it->second;
  }

  void reject(std::string reason);

  SinkFactory open_sink_;
  TableLabels labels_;
  std::map<std::string, Table, std::less<>> tables_;
  io::CsvLine line_;
  int64_t rows_written_ = 0;
  int64_t rejected_count_ = 0;
  std::string last_rejection_;
};

}  // namespace handarm::node
