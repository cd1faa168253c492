// A run log file (`fivebar log info/export/plot`, `fivebar replay`): the input written to a file,
// opened with the recorder's reader, every topic's messages walked and decoded as export does.
// Any file either reads or is refused with recorder::RecorderError; undecodable messages are
// skipped.
#include <ostream>

#include "fivebar/log_decode.hpp"
#include "fivebar/recorder/log_reader.hpp"
#include "fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const fivebar::fuzz::ScratchFile file(".db3");
  std::ostream nowhere(nullptr);
  try {
    const fivebar::recorder::LogReader log(file.write(data, size));
    static_cast<void>(log.lost_samples() + log.message_count());
    static_cast<void>(log.duration());
    for (const fivebar::recorder::TopicRecord& topic : log.topics()) {
      static_cast<void>(topic.rate());
      const fivebar::cli::Decoder* decode = fivebar::cli::find_decoder(topic.info.type);
      const std::int64_t ids[] = {topic.id};
      auto cursor = log.messages(ids);
      fivebar::cli::CsvWriter csv(nowhere);
      for (fivebar::recorder::MessageView message; cursor.next(message);) {
        if (decode == nullptr) continue;
        if (const auto decoded = (*decode)(message.data)) csv.row(*decoded);
      }
    }
  } catch (const fivebar::recorder::RecorderError&) {
  }
  return 0;
}
