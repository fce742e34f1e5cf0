// Campaign files (TOML), the input of `crushprobe campaign`: the file kind "campaign" of the schema
// (app/schema.hpp), read into a Campaign (probes/campaign.hpp). It shares the sections [probe], [crushing],
// [material], [walls], [solver], [contact] and [confinement] with job files; states read from checkpoints get
// the file's settings by the state handover (app/handover.hpp).
#pragma once
#include <string>

#include "app/schema.hpp"
#include "probes/campaign.hpp"

namespace cp {

// A campaign file as read: the campaign, and the keys whose file form differs from the plan's.
struct CampaignFile {
  Campaign plan;
  std::vector<std::string> models = {"reference", "noncrushable", "elastic"};  // [probe] models
  std::vector<double> damping;                                                // [study] damping
  std::vector<std::string> split;                                             // [study] split
};

const schema::FileKind<CampaignFile>& campaign_file_kind();
Campaign parse_campaign(const std::string& text, const std::string& source);
// Missing, unreadable, a directory, empty: InputError. The file's warnings go to stderr, or into *warnings.
Campaign load_campaign(const std::string& path, std::vector<std::string>* warnings = nullptr);

}  // namespace cp
